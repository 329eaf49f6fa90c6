"""Contact between cells: the area of the boundary patch two cells share.

Two cells that do not overlap touch over a patch of positive area only on a surface that both
use, with opposite senses (one below a plane and one above it, one inside a cylinder and one
outside). The patch is that surface cut by all the other half-spaces of both cells: a plane
cross-section (:func:`csgpt.csg.volume.slice_area`), or a region of a cylinder's side.
"""

from __future__ import annotations

import math

from csgpt.csg import tolerances
from csgpt.csg.aligned import AlignedCell, Circle, align
from csgpt.csg.area import (
    TWO_PI,
    Interval,
    arc_inside,
    cos_at_least,
    cos_at_most,
    interval_complement,
    interval_intersection,
    interval_length,
    sin_at_least,
    sin_at_most,
)
from csgpt.csg.cells import Cell
from csgpt.csg.quadrature import integrate
from csgpt.csg.surfaces import AxisCylinder, AxisPlane, Surface, coincide, other_axes
from csgpt.csg.volume import overlap_volume, slice_area

__all__ = ["adjacent", "boxes_touch", "contact_area", "touching"]


def boxes_touch(a: AlignedCell, b: AlignedCell) -> bool:
    """Whether the bounding boxes meet (closed, within the length tolerance)."""
    return all(
        lo_a <= hi_b + tolerances.LENGTH and lo_b <= hi_a + tolerances.LENGTH
        for (lo_a, hi_a), (lo_b, hi_b) in zip(a.box, b.box)
    )


def _shared_surfaces(a: Cell, b: Cell) -> list[Surface]:
    """Surfaces that ``a`` and ``b`` use with opposite senses, each listed once."""
    shared: list[Surface] = []
    for ha in a.halfspaces:
        for hb in b.halfspaces:
            opposite = ha.sense != hb.sense and coincide(ha.surface, hb.surface)
            if opposite and not any(coincide(ha.surface, s) for s in shared):
                shared.append(ha.surface)
    return shared


def _theta_where(cos_or_sin: str, value: float, r: float) -> list[float]:
    """Angles where ``centre + r cos(theta)`` (or sin) crosses ``value``, for a centred value."""
    x = value / r
    if not -1.0 <= x <= 1.0:
        return []
    if cos_or_sin == "cos":
        a = math.acos(x)
        return [a, TWO_PI - a]
    a = math.asin(x)
    return [a % TWO_PI, math.pi - a]


def _cylinder_patch(cell: AlignedCell, q: Circle) -> float:
    """Area of the side of cylinder ``q`` that lies in ``cell`` (closed)."""
    axis = q.axis
    u_axis, v_axis = other_axes(axis)
    (u0, u1), (v0, v1) = cell.planes[u_axis], cell.planes[v_axis]
    thetas = interval_intersection(cos_at_least((u0 - q.cu) / q.r), cos_at_most((u1 - q.cu) / q.r))
    thetas = interval_intersection(thetas, sin_at_least((v0 - q.cv) / q.r))
    thetas = interval_intersection(thetas, sin_at_most((v1 - q.cv) / q.r))
    disc = (q.cu, q.cv, q.r)
    across: list[tuple[bool, Circle]] = []
    for inside, circles in ((True, cell.inside), (False, cell.outside)):
        for c in circles:
            if c.axis == axis:
                arcs = arc_inside(disc, (c.cu, c.cv, c.r))
                thetas = interval_intersection(thetas, arcs if inside else interval_complement(arcs, 0.0, TWO_PI))
            else:
                across.append((inside, c))
    s0, s1 = cell.planes[axis]
    if not thetas or s1 - s0 <= 0.0:
        return 0.0
    if not across:
        return q.r * interval_length(thetas) * (s1 - s0) if math.isfinite(s1 - s0) else math.inf

    def length_along(theta: float) -> float:
        point = {u_axis: q.cu + q.r * math.cos(theta), v_axis: q.cv + q.r * math.sin(theta)}
        allowed: list[Interval] = [(s0, s1)]
        for inside, c in across:
            # c runs along u or v; on this line of q's side it is an interval of the axis of q.
            coord = v_axis if c.axis == u_axis else u_axis
            h2 = c.r * c.r - (point[coord] - c.centre_on(coord)) ** 2
            chord = [(c.centre_on(axis) - math.sqrt(h2), c.centre_on(axis) + math.sqrt(h2))] if h2 > 0.0 else []
            allowed = interval_intersection(allowed, chord if inside else interval_complement(chord, s0, s1))
        return interval_length(allowed)

    if not all(math.isfinite(x) for x in (s0, s1)) and not any(inside for inside, _ in across):
        return math.inf
    breaks: list[float] = []
    for _, c in across:
        coord = v_axis if c.axis == u_axis else u_axis
        centre, kind = (q.cu, "cos") if coord == u_axis else (q.cv, "sin")
        values = [c.centre_on(coord) - c.r, c.centre_on(coord) + c.r]
        for s in (s0, s1):
            h2 = c.r * c.r - (s - c.centre_on(axis)) ** 2
            if math.isfinite(s) and h2 >= 0.0:
                values += [c.centre_on(coord) - math.sqrt(h2), c.centre_on(coord) + math.sqrt(h2)]
        for x in values:
            breaks += _theta_where(kind, x - centre, q.r)
    return q.r * sum(integrate(length_along, lo, hi, breaks) for lo, hi in thetas)


def contact_area(a: Cell, b: Cell) -> float:
    """Area of the boundary patches across which two cells face each other (mm^2).

    Raises:
        UnsupportedSurfaceError: a cell has a general plane or cylinder.
    """
    if not boxes_touch(align(a), align(b)):
        return 0.0
    total = 0.0
    for surface in _shared_surfaces(a, b):
        rest = tuple(h for h in a.halfspaces + b.halfspaces if not coincide(h.surface, surface))
        if not rest:
            return math.inf
        cell = align(Cell(rest))
        if isinstance(surface, AxisPlane):
            total += slice_area(cell, surface.axis, surface.offset)
        elif isinstance(surface, AxisCylinder):
            total += _cylinder_patch(cell, Circle(surface.axis, *surface.center, surface.r))
    return total


def adjacent(a: Cell, b: Cell) -> bool:
    """Whether two cells share a boundary patch of positive area."""
    return contact_area(a, b) > tolerances.AREA


def touching(a: Cell, b: Cell) -> bool:
    """Whether two cells are joined: they overlap, or they share a patch of positive area."""
    if not boxes_touch(align(a), align(b)):
        return False
    return overlap_volume(a, b) > tolerances.VOLUME or adjacent(a, b)
