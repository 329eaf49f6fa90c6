"""Exact solids on the CAD kernel (the ``cad`` extra): cells as OCP shapes, and the reference checks.

:mod:`csgpt.cad.solids` builds a cell's solid with boolean operations; :mod:`csgpt.cad.reference`
runs the geometry checks of :mod:`csgpt.csg` again on those solids, to test the fast path
against; :mod:`csgpt.cad.checks` is the general part check (the core's, or the kernel's where
the core has none). Importing this package is cheap; the modules that build solids import the kernel.
"""

__all__: list[str] = []
