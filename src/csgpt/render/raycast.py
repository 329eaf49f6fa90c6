"""Where rays first enter a cell, computed exactly from its half-spaces (numpy only).

Along a ray ``o + t d`` every half-space of a cell is a set of ``t``: a plane gives a half-line,
the inside of a cylinder an interval, the outside of a cylinder the complement of one. The cell's
planes (axis-aligned or tilted) and inside cylinders make one interval ``[t0, t1]`` (the slab
method); each outside
cylinder then takes an open interval ``(a, b)`` out of it. The first entry is ``t0`` pushed past
every hole interval it falls in, which takes at most one pass per hole. No tessellation: flat
faces are flat and round faces round at every size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from csgpt.csg.aligned import axis_box, tilt_of
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import (
    AxisCylinder,
    AxisPlane,
    Plane,
    Surface,
    XCylinder,
    XPlane,
    YCylinder,
    YPlane,
    ZCylinder,
    ZPlane,
    other_axes,
)
from csgpt.errors import UnsupportedSurfaceError

__all__ = ["RayCell", "first_hits"]

Array = NDArray[np.floating]
AnyCylinder = XCylinder | YCylinder | ZCylinder

_PARALLEL = 1e-12
"""A direction component below this counts as zero: the ray runs parallel to the plane or cylinder."""


@dataclass(frozen=True)
class RayCell:
    """A cell read for ray casting: its tightest plane on each side of each axis, and its cylinders.

    Attributes:
        lo: for each axis, the offset of the plane the cell lies above (``-inf`` if none) and its surface.
        hi: for each axis, the offset of the plane the cell lies below (``inf`` if none) and its surface.
        tilted: the general planes' half-spaces, each as the unit normal ``n`` and offset ``h`` of
            the side ``n . x <= h`` the cell keeps, with its plane.
        inside: cylinders the cell lies inside.
        outside: cylinders the cell lies outside of (holes).
    """

    lo: tuple[tuple[float, Surface | None], ...]
    hi: tuple[tuple[float, Surface | None], ...]
    tilted: tuple[tuple[tuple[float, float, float], float, Plane], ...]
    inside: tuple[AnyCylinder, ...]
    outside: tuple[AnyCylinder, ...]

    @classmethod
    def of(cls, cell: Cell) -> RayCell:
        """Read a cell of planes (axis-aligned or tilted) and axis-parallel cylinders.

        Raises:
            UnsupportedSurfaceError: the cell has a general (tilted) cylinder.
            GeometryError: a plane has no direction (a zero normal).
        """
        lo: list[tuple[float, Surface | None]] = [(-math.inf, None)] * 3
        hi: list[tuple[float, Surface | None]] = [(math.inf, None)] * 3
        tilted: dict[tuple[tuple[float, float, float], float], Plane] = {}
        inside: list[AnyCylinder] = []
        outside: list[AnyCylinder] = []
        for h in cell.halfspaces:
            s = h.surface
            if isinstance(s, AxisPlane):
                if h.sense > 0 and s.offset > lo[s.axis][0]:
                    lo[s.axis] = (s.offset, s)
                elif h.sense < 0 and s.offset < hi[s.axis][0]:
                    hi[s.axis] = (s.offset, s)
            elif isinstance(s, AxisCylinder):
                group = inside if h.sense < 0 else outside
                if s not in group:
                    group.append(s)
            elif isinstance(s, Plane):
                t = tilt_of(h)  # the kept side as n . x <= d, n a unit vector
                tilted.setdefault((t.n, t.d), s)
            else:
                raise UnsupportedSurfaceError(s)
        planes = tuple((n, offset, s) for (n, offset), s in tilted.items())
        return cls(tuple(lo), tuple(hi), planes, tuple(inside), tuple(outside))

    @property
    def surfaces(self) -> tuple[Surface, ...]:
        """The surfaces that :func:`first_hits` indexes: lo planes, hi planes, tilted planes, inside, outside."""
        planes = [s for _, s in self.lo + self.hi if s is not None]
        return (*planes, *(s for _, _, s in self.tilted), *self.inside, *self.outside)

    def box(self) -> tuple[tuple[float, float], ...]:
        """The bounding box (intervals on x, y, z; infinite where nothing bounds the cell).

        Tilted planes cut the box of the axis planes and cylinders further: the box is then that
        of the corners of all the planes and the cylinders' bounding planes
        (:func:`csgpt.csg.aligned.axis_box`), so a wedge closed by a tilted plane alone is bounded.
        """
        lo = [v for v, _ in self.lo]
        hi = [v for v, _ in self.hi]
        for c in self.inside:
            for axis, centre in zip(other_axes(c.axis), c.center):
                lo[axis] = max(lo[axis], centre - c.r)
                hi[axis] = min(hi[axis], centre + c.r)
        if not self.tilted:
            return tuple(zip(lo, hi))
        axis_planes = (XPlane, YPlane, ZPlane)
        slabs = [Halfspace(axis_planes[k](lo[k]), 1) for k in range(3) if math.isfinite(lo[k])]
        slabs += [Halfspace(axis_planes[k](hi[k]), -1) for k in range(3) if math.isfinite(hi[k])]
        slabs += [Halfspace(Plane(*n, offset), -1) for n, offset, _ in self.tilted]
        return axis_box(Cell(tuple(slabs)))


def _cylinder_interval(c: AxisCylinder, o: Array, d: Array) -> tuple[Array, Array]:
    """The ``t`` interval of each ray inside the cylinder (empty as ``lo >= hi``)."""
    u, v = other_axes(c.axis)
    cu, cv = c.center
    du, dv = float(d[u]), float(d[v])
    ou, ov = o[:, u] - np.float32(cu), o[:, v] - np.float32(cv)
    a = du * du + dv * dv
    if a < _PARALLEL:
        inside = ou * ou + ov * ov < c.r * c.r
        lo = np.full(len(o), np.inf, dtype=o.dtype)
        hi = np.full(len(o), -np.inf, dtype=o.dtype)
        lo[inside], hi[inside] = -np.inf, np.inf
        return lo, hi
    b = ou * du + ov * dv
    disc = b * b - a * (ou * ou + ov * ov - c.r * c.r)
    miss = disc <= 0.0
    root = np.sqrt(np.maximum(disc, 0.0, out=disc), out=disc)
    lo = (-b - root) / a
    hi = (root - b) / a
    lo[miss], hi[miss] = np.inf, -np.inf
    return lo, hi


def first_hits(cell: RayCell, origins: Array, direction: Array) -> tuple[Array, NDArray[np.int64]]:
    """Where rays ``origins + t * direction`` (``t > 0``) first enter the cell.

    Args:
        cell: the cell, read by :meth:`RayCell.of`.
        origins: ray origins, shape ``(n, 3)``, all outside the cell's bounding box; their dtype
            (float32 or float64) is the precision of the result.
        direction: one unit direction for every ray, shape ``(3,)``.

    Returns:
        For each ray, the distance to the first hit (``inf`` on a miss), and the index into
        :attr:`RayCell.surfaces` of the surface hit (``-1`` on a miss).
    """
    n = len(origins)
    t0 = np.zeros(n, dtype=origins.dtype)
    t1 = np.full(n, np.inf, dtype=origins.dtype)
    which = np.full(n, -1, dtype=np.int64)
    index = 0
    for lower, side in ((True, cell.lo), (False, cell.hi)):
        for axis, (offset, surface) in enumerate(side):
            if surface is None:
                continue
            d = float(direction[axis])
            if abs(d) < _PARALLEL:
                outside = origins[:, axis] <= offset if lower else origins[:, axis] >= offset
                t1[outside] = -np.inf
            else:
                t = (np.float32(offset) - origins[:, axis]) * np.float32(1.0 / d)
                if (d > 0) == lower:  # the ray enters the half-space through this plane
                    np.copyto(which, index, where=t > t0)
                    np.maximum(t0, t, out=t0)
                else:
                    np.minimum(t1, t, out=t1)
            index += 1
    for normal, level, _ in cell.tilted:
        nd = float(np.dot(normal, direction))
        start = origins @ np.asarray(normal, dtype=origins.dtype)
        if abs(nd) < _PARALLEL:
            t1[start >= level] = -np.inf
        else:
            t = (np.asarray(level, dtype=origins.dtype) - start) * np.asarray(1.0 / nd, dtype=origins.dtype)
            if nd < 0:  # the ray enters the kept side through this plane
                np.copyto(which, index, where=t > t0)
                np.maximum(t0, t, out=t0)
            else:
                np.minimum(t1, t, out=t1)
        index += 1
    for c in cell.inside:
        lo, hi = _cylinder_interval(c, origins, direction)
        np.copyto(which, index, where=lo > t0)
        np.maximum(t0, lo, out=t0)
        np.minimum(t1, hi, out=t1)
        index += 1
    holes = [_cylinder_interval(c, origins, direction) for c in cell.outside]
    for _ in holes:
        for k, (lo, hi) in enumerate(holes):
            within = (lo < t0) & (t0 < hi)
            np.copyto(t0, hi, where=within)
            np.copyto(which, index + k, where=within)
    miss = (t0 >= t1) | (which < 0) | ~np.isfinite(t0)
    t0[miss] = np.inf
    which[miss] = -1
    return t0, which
