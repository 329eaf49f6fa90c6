"""Verifying a conversion: the exact checks of the core, or the CAD kernel's where the core has none.

GEOUNED sometimes leaves auxiliary planes that are not axis-aligned; the core does not model
those, so cells with them are checked on the CAD kernel instead (slower, equally exact).
"""

from __future__ import annotations

from collections.abc import Sequence

from csgpt.csg.cells import Cell
from csgpt.csg.checks import PartCheck, check_part

__all__ = ["check_cells"]


def check_cells(cells: Sequence[Cell]) -> PartCheck:
    """Volumes, boundedness, overlaps and contacts of the cells, by the fastest exact route."""
    if all(c.is_axis_aligned for c in cells):
        return check_part(cells)
    from csgpt.cad.reference import reference_check_part

    return reference_check_part(cells)
