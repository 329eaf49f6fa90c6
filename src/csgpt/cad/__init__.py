"""Exact solids on the CAD kernel (the ``cad`` extra): cells as OCP shapes, and the reference checks.

:mod:`csgpt.cad.solids` builds a cell's solid with boolean operations; :mod:`csgpt.cad.reference`
runs the geometry checks of :mod:`csgpt.csg` again on those solids, to test the fast path
against. Importing this package is cheap; its modules import the kernel.
"""

__all__: list[str] = []
