"""A cell read as the fast checks see it: a box from its axis planes, circles from its cylinders,
and the half-spaces of its tilted planes."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.polytope import Tilt, corners, polytope_box
from csgpt.csg.surfaces import AxisCylinder, AxisPlane, Plane, other_axes
from csgpt.csg.tolerances import LENGTH
from csgpt.errors import GeometryError, UnsupportedSurfaceError

__all__ = [
    "AlignedCell",
    "Box",
    "Circle",
    "Tilt",
    "align",
    "axis_box",
    "bounding_box",
    "plane_bounds",
    "pruned",
    "tilt_of",
]

_AXIS_LIKE = 1e-12
"""A unit normal whose other components are all below this is taken for the axis itself."""

Box = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
"""Closed intervals on x, y and z; bounds may be infinite, and lo > hi means empty."""


@dataclass(frozen=True, slots=True)
class Circle:
    """A cylinder's cross-section: the axis it runs along, its centre on the other two axes, its radius."""

    axis: int
    cu: float
    cv: float
    r: float

    def centre_on(self, axis: int) -> float:
        """The centre's coordinate on ``axis`` (one of the two axes the cylinder is not along)."""
        u, _ = other_axes(self.axis)
        return self.cu if axis == u else self.cv


@dataclass(frozen=True, slots=True)
class AlignedCell:
    """A cell as intervals from its planes, plus the cylinders it lies inside and outside of.

    Attributes:
        planes: the intersection of its axis-plane half-spaces, as a box.
        inside: cylinders the cell lies inside (``-S``).
        outside: cylinders the cell lies outside of (``+S``).
        tilted: the half-spaces of its planes that are not perpendicular to an axis.
    """

    planes: Box
    inside: tuple[Circle, ...]
    outside: tuple[Circle, ...]
    tilted: tuple[Tilt, ...] = ()

    @property
    def box(self) -> Box:
        """The bounding box: the plane box clipped by the extent of every inside cylinder and the tilted planes."""
        lo = [iv[0] for iv in self.planes]
        hi = [iv[1] for iv in self.planes]
        for c in self.inside:
            for axis, centre in zip(other_axes(c.axis), (c.cu, c.cv)):
                lo[axis] = max(lo[axis], centre - c.r)
                hi[axis] = min(hi[axis], centre + c.r)
        if self.tilted:
            # A corner solved with a tilted plane lands a last bit off the axis plane it lies on
            # (12.700000000000001 for 12.7): that bound is the plane's, or the part's top face
            # would not be the top of its box.
            cut = polytope_box(self.rows)
            lo = [a if abs(b - a) <= LENGTH else b for a, (b, _) in zip(lo, cut)]
            hi = [a if abs(b - a) <= LENGTH else b for a, (_, b) in zip(hi, cut)]
        return (lo[0], hi[0]), (lo[1], hi[1]), (lo[2], hi[2])

    def extent(self, axis: int) -> tuple[float, float]:
        """The range of every coordinate that a surface of the cell puts on ``axis``.

        Beyond it the cell's cross-sections perpendicular to ``axis`` no longer change.
        """
        values = [v for v in self.planes[axis] if math.isfinite(v)]
        for c in self.inside + self.outside:
            if c.axis != axis:
                centre = c.centre_on(axis)
                values += [centre - c.r, centre + c.r]
        return (min(values), max(values)) if values else (0.0, 0.0)

    @property
    def cylinders(self) -> tuple[Circle, ...]:
        return self.inside + self.outside

    @property
    def plane_rows(self) -> tuple[tuple[float, float, float, float], ...]:
        """The cell's planes, axis-aligned and tilted, as rows ``(n, d)`` of ``n . x <= d``."""
        rows: list[tuple[float, float, float, float]] = []
        for axis, (lo, hi) in enumerate(self.planes):
            n = (float(axis == 0), float(axis == 1), float(axis == 2))
            if math.isfinite(hi):
                rows.append((n[0], n[1], n[2], hi))
            if math.isfinite(lo):
                rows.append((-n[0], -n[1], -n[2], -lo))
        return (*rows, *((t.n[0], t.n[1], t.n[2], t.d) for t in self.tilted))

    @property
    def rows(self) -> tuple[tuple[float, float, float, float], ...]:
        """The polytope holding the cell as rows ``(n, d)`` of ``n . x <= d``: its planes and the
        slabs of its inside cylinders."""
        slabs: list[tuple[float, float, float, float]] = []
        for c in self.inside:
            for axis, centre in zip(other_axes(c.axis), (c.cu, c.cv)):
                n = (float(axis == 0), float(axis == 1), float(axis == 2))
                slabs += [(n[0], n[1], n[2], centre + c.r), (-n[0], -n[1], -n[2], -(centre - c.r))]
        return tuple(dict.fromkeys((*self.plane_rows, *slabs)))

    def corners(self) -> list[tuple[float, float, float]]:
        """The corners of the polytope of :attr:`rows` that lie within the far box (none for an empty cell)."""
        return [(p[0], p[1], p[2]) for p in corners(self.rows).tolist() if max(abs(x) for x in p) < 1e8]


@lru_cache(maxsize=8192)
def tilt_of(h: Halfspace) -> Tilt:
    """The half-space of a general plane as ``n . x <= d`` with ``n`` a unit vector.

    Raises:
        GeometryError: the plane's normal is zero or not finite.
    """
    s = h.surface
    assert isinstance(s, Plane)
    norm = math.hypot(s.a, s.b, s.c)
    if not (math.isfinite(norm) and norm > 0.0 and math.isfinite(s.d)):
        raise GeometryError(f"{s} has no direction: its normal (a, b, c) must be a non-zero vector")
    sign = -1.0 if h.sense > 0 else 1.0  # -S is a x + b y + c z < d
    n = (sign * s.a / norm, sign * s.b / norm, sign * s.c / norm)
    return Tilt((n[0] + 0.0, n[1] + 0.0, n[2] + 0.0), sign * s.d / norm + 0.0)


def _axis_of(t: Tilt) -> int | None:
    """The axis a plane's unit normal runs along, if it runs along one."""
    big = [i for i, x in enumerate(t.n) if abs(x) > _AXIS_LIKE]
    return big[0] if len(big) == 1 else None


def _split(cell: Cell) -> tuple[Box, tuple[Tilt, ...]]:
    """The box of the cell's planes perpendicular to an axis (general planes among them) and its tilted planes."""
    lo = [-math.inf] * 3
    hi = [math.inf] * 3
    tilted: list[Tilt] = []
    for h in cell.halfspaces:
        s = h.surface
        if isinstance(s, AxisPlane):
            if h.sense > 0:
                lo[s.axis] = max(lo[s.axis], s.offset)
            else:
                hi[s.axis] = min(hi[s.axis], s.offset)
        elif isinstance(s, Plane):
            t = tilt_of(h)
            axis = _axis_of(t)
            if axis is None:
                tilted.append(t)
            elif t.n[axis] > 0:
                hi[axis] = min(hi[axis], t.d / t.n[axis])
            else:
                lo[axis] = max(lo[axis], t.d / t.n[axis])
    return ((lo[0], hi[0]), (lo[1], hi[1]), (lo[2], hi[2])), tuple(dict.fromkeys(tilted))


def plane_bounds(cell: Cell) -> Box:
    """The intersection of the cell's half-spaces of planes perpendicular to an axis, as a box
    (other surfaces are ignored)."""
    return _split(cell)[0]


def _circles(cell: Cell, sense: int) -> tuple[Circle, ...]:
    found = (h.surface for h in cell.halfspaces if h.sense == sense and isinstance(h.surface, AxisCylinder))
    return tuple(dict.fromkeys(Circle(s.axis, *s.center, s.r) for s in found))


def axis_box(cell: Cell) -> Box:
    """The box of the cell's planes and inside cylinders; general cylinders only cut it further."""
    planes, tilted = _split(cell)
    return AlignedCell(planes, _circles(cell, -1), (), tilted).box


def bounding_box(cells: Sequence[Cell]) -> tuple[list[float], list[float]]:
    """The box around the part, from its axis-aligned surfaces (general planes only cut it further)."""
    lo, hi = [math.inf] * 3, [-math.inf] * 3
    for cell in cells:
        for axis, (a, b) in enumerate(axis_box(cell)):
            if math.isfinite(a):
                lo[axis] = min(lo[axis], a)
            if math.isfinite(b):
                hi[axis] = max(hi[axis], b)
    return [x if math.isfinite(x) else 0.0 for x in lo], [x if math.isfinite(x) else 0.0 for x in hi]


@lru_cache(maxsize=8192)
def align(cell: Cell) -> AlignedCell:
    """Read a cell of planes (tilted ones too) and axis-parallel cylinders (kept for cells seen again).

    Raises:
        UnsupportedSurfaceError: a surface is a general cylinder.
        GeometryError: a general plane has no normal.
    """
    for h in cell.halfspaces:
        if not isinstance(h.surface, (AxisPlane, AxisCylinder, Plane)):
            raise UnsupportedSurfaceError(h.surface)
    planes, tilted = _split(cell)
    return pruned(AlignedCell(planes, _circles(cell, -1), _circles(cell, 1), tilted))


def pruned(cell: AlignedCell) -> AlignedCell:
    """The cell without the tilted half-spaces that hold on all of its axis planes' and inside cylinders' box.

    Such a half-space (a chamfer far from a hole's box) holds on all of the cell: leaving it out
    changes nothing but the work.
    """
    if not cell.tilted:
        return cell
    box = AlignedCell(cell.planes, cell.inside, ()).box
    if not all(math.isfinite(x) for iv in box for x in iv):
        return cell
    corners = [(x, y, z) for x in box[0] for y in box[1] for z in box[2]]
    cutting = tuple(t for t in cell.tilted if max(t.evaluate(p) for p in corners) > 1e-12 * (1.0 + abs(t.d)))
    return cell if len(cutting) == len(cell.tilted) else AlignedCell(cell.planes, cell.inside, cell.outside, cutting)
