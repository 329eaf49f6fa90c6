"""Contact between cells: the area of the boundary patch two cells share.

Two cells that do not overlap touch over a patch of positive area only on a surface that both
use, with opposite senses (one below a plane and one above it, one inside a cylinder and one
outside). The patch is that surface cut by all the other half-spaces of both cells: a plane
cross-section (:func:`csgpt.csg.volume.slice_area`), a tilted plane's patch
(:func:`csgpt.csg.plane_patch.plane_patch`), or a region of a cylinder's side.
"""

from __future__ import annotations

import math

from csgpt.csg import tolerances
from csgpt.csg.aligned import AlignedCell, Circle, align, tilt_of
from csgpt.csg.area import (
    TWO_PI,
    Interval,
    arc_inside,
    cos_at_least,
    cos_at_most,
    cos_from_at_most,
    interval_complement,
    interval_intersection,
    interval_length,
    sin_at_least,
    sin_at_most,
)
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.plane_patch import plane_patch
from csgpt.csg.polytope import Tilt
from csgpt.csg.quadrature import integrate
from csgpt.csg.surfaces import AxisCylinder, AxisPlane, Plane, Surface, coincide, other_axes
from csgpt.csg.volume import overlap_volume, slice_area
from csgpt.csg.work import spend

__all__ = ["adjacent", "boxes_touch", "contact_area", "touching"]


def boxes_touch(a: AlignedCell, b: AlignedCell) -> bool:
    """Whether the bounding boxes meet (closed, within the length tolerance)."""
    return all(
        lo_a <= hi_b + tolerances.LENGTH and lo_b <= hi_a + tolerances.LENGTH
        for (lo_a, hi_a), (lo_b, hi_b) in zip(a.box, b.box)
    )


def _same_tilt(a: Tilt, b: Tilt) -> bool:
    return all(abs(x - y) <= tolerances.LENGTH for x, y in zip((*a.n, a.d), (*b.n, b.d)))


def _same_set(a: Surface, b: Surface) -> bool:
    """Whether two surfaces are the same point set (a general plane written either way round)."""
    if type(a) is not type(b):
        return False
    if a == b:
        return True
    if isinstance(a, Plane) and isinstance(b, Plane):
        ta = tilt_of(Halfspace(a, -1))
        return _same_tilt(ta, tilt_of(Halfspace(b, -1))) or _same_tilt(ta, tilt_of(Halfspace(b, 1)))
    return coincide(a, b)


def _facing(a: Halfspace, b: Halfspace) -> bool:
    """Whether two half-spaces lie on opposite sides of one surface."""
    if type(a.surface) is not type(b.surface):
        return False
    if a.surface == b.surface:
        return a.sense != b.sense
    if isinstance(a.surface, Plane) and isinstance(b.surface, Plane):
        return _same_tilt(tilt_of(a), tilt_of(-b))
    return a.sense != b.sense and coincide(a.surface, b.surface)


def _shared_surfaces(a: Cell, b: Cell) -> list[Halfspace]:
    """The half-spaces of ``a`` whose surface ``b`` uses with the opposite sense, one for each surface."""
    shared: list[Halfspace] = []
    for ha in a.halfspaces:
        for hb in b.halfspaces:
            if _facing(ha, hb) and not any(_same_set(ha.surface, s.surface) for s in shared):
                shared.append(ha)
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


def _theta_solutions(a: float, b: float, c: float) -> list[float]:
    """Angles where ``a cos(theta) + b sin(theta) = c``."""
    rho = math.hypot(a, b)
    if rho <= 0.0 or abs(c) > rho:
        return []
    phase, half = math.atan2(b, a), math.acos(c / rho)
    return [(phase - half) % TWO_PI, (phase + half) % TWO_PI]


def _cylinder_patch(cell: AlignedCell, q: Circle) -> float:
    """Area of the side of cylinder ``q`` that lies in ``cell`` (closed)."""
    axis = q.axis
    u_axis, v_axis = other_axes(axis)
    (u0, u1), (v0, v1) = cell.planes[u_axis], cell.planes[v_axis]
    thetas = interval_intersection(cos_at_least((u0 - q.cu) / q.r), cos_at_most((u1 - q.cu) / q.r))
    thetas = interval_intersection(thetas, sin_at_least((v0 - q.cv) / q.r))
    thetas = interval_intersection(thetas, sin_at_most((v1 - q.cv) / q.r))
    # A tilted plane's condition on the side point (theta, s): a cos + b sin + n_axis s <= rhs.
    leaning: list[tuple[float, float, float, float]] = []
    for t in cell.tilted:
        a, b = t.n[u_axis] * q.r, t.n[v_axis] * q.r
        rhs = t.d - t.n[u_axis] * q.cu - t.n[v_axis] * q.cv
        if t.n[axis] == 0.0:  # parallel to the cylinder: an arc of angles
            rho = math.hypot(a, b)
            keep = (
                cos_from_at_most(math.atan2(b, a), rhs / rho) if rho > 0.0 else ([] if rhs < 0.0 else [(0.0, TWO_PI)])
            )
            thetas = interval_intersection(thetas, keep)
        else:
            leaning.append((a, b, t.n[axis], rhs))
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
    if not across and not leaning:
        return q.r * interval_length(thetas) * (s1 - s0) if math.isfinite(s1 - s0) else math.inf

    def bounds_at(theta: float) -> tuple[float, float]:
        lo, hi = s0, s1
        for a, b, k, rhs in leaning:
            bound = (rhs - a * math.cos(theta) - b * math.sin(theta)) / k
            lo, hi = (lo, min(hi, bound)) if k > 0 else (max(lo, bound), hi)
        return lo, hi

    def length_along(theta: float) -> float:
        spend(1 + len(across) + len(leaning))
        point = {u_axis: q.cu + q.r * math.cos(theta), v_axis: q.cv + q.r * math.sin(theta)}
        lo, hi = bounds_at(theta)
        allowed: list[Interval] = [(lo, hi)] if lo < hi else []
        for inside, c in across:
            # c runs along u or v; on this line of q's side it is an interval of the axis of q.
            coord = v_axis if c.axis == u_axis else u_axis
            h2 = c.r * c.r - (point[coord] - c.centre_on(coord)) ** 2
            chord = [(c.centre_on(axis) - math.sqrt(h2), c.centre_on(axis) + math.sqrt(h2))] if h2 > 0.0 else []
            allowed = interval_intersection(allowed, chord if inside else interval_complement(chord, lo, hi))
        return interval_length(allowed)

    open_above = s1 == math.inf and not any(k > 0 for _, _, k, _ in leaning)
    open_below = s0 == -math.inf and not any(k < 0 for _, _, k, _ in leaning)
    if (open_above or open_below) and not any(inside for inside, _ in across):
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
    for i, (a, b, k, rhs) in enumerate(leaning):
        for s in (s0, s1):  # where the tilted bound meets a plane across the axis
            if math.isfinite(s):
                breaks += _theta_solutions(a, b, rhs - k * s)
        for a2, b2, k2, rhs2 in leaning[i + 1 :]:  # where two tilted bounds cross
            breaks += _theta_solutions(a / k - a2 / k2, b / k - b2 / k2, rhs / k - rhs2 / k2)
    return q.r * sum(integrate(length_along, lo, hi, breaks) for lo, hi in thetas)


def contact_area(a: Cell, b: Cell) -> float:
    """Area of the boundary patches across which two cells face each other (mm^2).

    Raises:
        UnsupportedSurfaceError: a cell has a general cylinder.
    """
    if not boxes_touch(align(a), align(b)):
        return 0.0
    total = 0.0
    for shared in _shared_surfaces(a, b):
        surface = shared.surface
        rest = tuple(h for h in a.halfspaces + b.halfspaces if not _same_set(h.surface, surface))
        if not rest:
            return math.inf
        cell = align(Cell(rest))
        if isinstance(surface, AxisPlane):
            total += slice_area(cell, surface.axis, surface.offset)
        elif isinstance(surface, AxisCylinder):
            total += _cylinder_patch(cell, Circle(surface.axis, *surface.center, surface.r))
        elif isinstance(surface, Plane):
            total += plane_patch(cell, tilt_of(shared))
    return total


def adjacent(a: Cell, b: Cell) -> bool:
    """Whether two cells share a boundary patch of positive area."""
    return contact_area(a, b) > tolerances.AREA


def touching(a: Cell, b: Cell) -> bool:
    """Whether two cells are joined: they overlap, or they share a patch of positive area."""
    if not boxes_touch(align(a), align(b)):
        return False
    return overlap_volume(a, b) > tolerances.VOLUME or adjacent(a, b)
