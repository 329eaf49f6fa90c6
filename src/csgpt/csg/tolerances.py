"""Every tolerance of the geometry checks, in one place (lengths in mm).

The checks compare numbers against these; nothing else in the package hides a tolerance.
Surfaces themselves compare exactly (``==`` and ``hash`` agree); tolerant comparison is the
explicit function :func:`csgpt.csg.surfaces.coincide`.
"""

LENGTH = 1e-6
"""Two coordinates closer than this are the same coordinate (mm)."""

AREA = 1e-6
"""A contact patch larger than this has positive area (mm^2)."""

VOLUME = 1e-6
"""A cell or an overlap larger than this has positive volume (mm^3)."""

QUADRATURE_NODES = 10
"""Gauss-Legendre nodes per sub-interval where a volume or area must be integrated numerically."""

QUADRATURE_RELATIVE = 1e-9
"""Adaptive integration stops bisecting when halves and whole agree to this relative error."""
