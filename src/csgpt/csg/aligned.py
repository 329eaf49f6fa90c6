"""A cell read as the fast checks see it: a box from its planes, and circles from its cylinders."""

from __future__ import annotations

import math
from dataclasses import dataclass

from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import AxisCylinder, AxisPlane, other_axes
from csgpt.errors import UnsupportedSurfaceError

__all__ = ["AlignedCell", "Box", "Circle", "align", "axis_box", "plane_bounds"]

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
        planes: the intersection of its plane half-spaces, as a box.
        inside: cylinders the cell lies inside (``-S``).
        outside: cylinders the cell lies outside of (``+S``).
    """

    planes: Box
    inside: tuple[Circle, ...]
    outside: tuple[Circle, ...]

    @property
    def box(self) -> Box:
        """The bounding box: the plane box clipped by the extent of every inside cylinder."""
        lo = [iv[0] for iv in self.planes]
        hi = [iv[1] for iv in self.planes]
        for c in self.inside:
            for axis, centre in zip(other_axes(c.axis), (c.cu, c.cv)):
                lo[axis] = max(lo[axis], centre - c.r)
                hi[axis] = min(hi[axis], centre + c.r)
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


def plane_bounds(cell: Cell) -> Box:
    """The intersection of the cell's axis-plane half-spaces, as a box (other surfaces are ignored)."""
    lo = [-math.inf] * 3
    hi = [math.inf] * 3
    for h in cell.halfspaces:
        s = h.surface
        if isinstance(s, AxisPlane):
            if h.sense > 0:
                lo[s.axis] = max(lo[s.axis], s.offset)
            else:
                hi[s.axis] = min(hi[s.axis], s.offset)
    return (lo[0], hi[0]), (lo[1], hi[1]), (lo[2], hi[2])


def _circles(cell: Cell, sense: int) -> tuple[Circle, ...]:
    found = (h.surface for h in cell.halfspaces if h.sense == sense and isinstance(h.surface, AxisCylinder))
    return tuple(dict.fromkeys(Circle(s.axis, *s.center, s.r) for s in found))


def axis_box(cell: Cell) -> Box:
    """The box of the cell's axis planes and inside cylinders; general surfaces only cut it further."""
    return AlignedCell(plane_bounds(cell), _circles(cell, -1), ()).box


def align(cell: Cell) -> AlignedCell:
    """Read a cell of axis-aligned surfaces.

    Raises:
        UnsupportedSurfaceError: a surface is a general plane or cylinder.
    """
    for h in cell.halfspaces:
        if not isinstance(h.surface, (AxisPlane, AxisCylinder)):
            raise UnsupportedSurfaceError(h.surface)
    return AlignedCell(plane_bounds(cell), _circles(cell, -1), _circles(cell, 1))
