"""From GEOUNED's cells to the project's: millimetres, snapped numbers, axis-aligned surfaces.

GEOUNED writes centimetres and long floats (``0.5000000000000001``); the project stores mm
rounded to the script format's 6 decimals. GEOUNED also cuts the corner left beside a
rounded edge with an auxiliary diagonal plane, the chord of a quarter of the cylinder. When the
cell's own planes already stop at the chord's two ends, the corner lies in that quarter's
square, where the two axis planes through the cylinder's axis cut it exactly as the chord does,
so the diagonal plane is replaced by them. Every replacement is checked afterwards, when
the converter compares the cells' volume with the CAD solid's.
"""

from __future__ import annotations

import math
from dataclasses import fields

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import AxisCylinder, Plane, Surface, XPlane, YPlane, ZPlane, axis_plane, other_axes
from csgpt.script.writer import DECIMALS

__all__ = ["project_cells", "to_millimetres"]

CM = 10.0
_LENGTHS = {"x0", "y0", "z0", "r", "d"}
_ON_PLANE = 1e-6  # mm: how close a chord's end must be to the diagonal plane
SNAP = 1e-12
"""A general plane becomes an axis plane only when its normal is that axis up to rounding: snapping
a face that is really tilted (by 1e-4 rad, say) turns GEOUNED's converging planes into parallel
ones and its cells into unbounded slabs."""


def _snap(x: float) -> float:
    return round(x, DECIMALS) + 0.0  # + 0.0 turns -0.0 into 0.0


def to_millimetres(surface: Surface) -> Surface:
    """The surface with its lengths turned from cm to mm and snapped to the script format's decimals."""
    if isinstance(surface, Plane):
        norm = math.sqrt(surface.a**2 + surface.b**2 + surface.c**2)
        surface = Plane(surface.a / norm, surface.b / norm, surface.c / norm, surface.d / norm)
    changes = {
        f.name: _snap(getattr(surface, f.name) * CM) if f.name in _LENGTHS else getattr(surface, f.name)
        for f in fields(surface)
    }
    return type(surface)(**changes)


def _as_axis_plane(h: Halfspace) -> Halfspace:
    """A general plane whose normal is a coordinate axis, as that axis's plane."""
    s = h.surface
    if not isinstance(s, Plane):
        return h
    normal = (s.a, s.b, s.c)
    for axis, n in enumerate(normal):
        if abs(n) >= 1.0 - SNAP:
            sign = 1 if n > 0 else -1
            return Halfspace(axis_plane(axis, _snap(s.d / n)), h.sense * sign)  # type: ignore[arg-type]
    return h


def _quadrant_planes(h: Halfspace, cell: Cell) -> tuple[Halfspace, Halfspace] | None:
    """The two axis planes that replace a diagonal chord plane of one of the cell's outside cylinders."""
    s = h.surface
    assert isinstance(s, Plane)
    normal = (s.a, s.b, s.c)
    for other in cell.halfspaces:
        q = other.surface
        if not (isinstance(q, AxisCylinder) and other.sense > 0 and abs(normal[q.axis]) < 1e-9):
            continue
        u, v = other_axes(q.axis)
        cu, cv = q.center
        for su in (-1, 1):
            for sv in (-1, 1):
                ends = ((cu + su * q.r, cv), (cu, cv + sv * q.r))
                if all(abs(normal[u] * a + normal[v] * b - s.d) <= _ON_PLANE for a, b in ends):
                    centre_side = normal[u] * cu + normal[v] * cv - s.d
                    if h.sense * centre_side >= 0:
                        return None  # the cell keeps the centre's side: not a corner
                    if not (_stops_at(cell, u, cu + su * q.r, su) and _stops_at(cell, v, cv + sv * q.r, sv)):
                        return None  # the cell reaches past the quarter's square
                    return (
                        Halfspace(axis_plane(u, cu), 1 if su > 0 else -1),
                        Halfspace(axis_plane(v, cv), 1 if sv > 0 else -1),
                    )
    return None


def _stops_at(cell: Cell, axis: int, value: float, direction: int) -> bool:
    """Whether one of the cell's axis planes keeps it from going past ``value`` in ``-direction``."""
    for h in cell.halfspaces:
        p = h.surface
        if isinstance(p, (XPlane, YPlane, ZPlane)) and p.axis == axis:
            if direction < 0 and h.sense > 0 and p.offset >= value - _ON_PLANE:
                return True
            if direction > 0 and h.sense < 0 and p.offset <= value + _ON_PLANE:
                return True
    return False


def project_cells(cells: tuple[Cell, ...]) -> tuple[Cell, ...]:
    """GEOUNED's cells in the project's terms: mm, snapped, diagonal corner planes replaced.

    Surfaces that cannot be made axis-aligned are left as they are, for the filter to report.
    """
    out = []
    for cell in cells:
        mm = Cell(tuple(_as_axis_plane(Halfspace(to_millimetres(h.surface), h.sense)) for h in cell.halfspaces))
        halfspaces: list[Halfspace] = []
        for h in mm.halfspaces:
            replacement = _quadrant_planes(h, mm) if isinstance(h.surface, Plane) else None
            halfspaces.extend(replacement if replacement else (h,))
        out.append(Cell(tuple(dict.fromkeys(halfspaces))))
    return tuple(out)
