"""Exact area of a plane region bounded by lines and circles.

The region is a rectangle, minus excluded bands, inside some discs and outside some holes.
Its area is the boundary integral of Green's theorem, ``1/2 * closed integral of (u dv - v du)``,
taken over the pieces of each boundary curve (rectangle edge or circle) that lie inside all
the other constraints; holes are walked clockwise. Every piece is an interval of a line or an
arc of a circle, so the area is exact up to rounding.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

from csgpt.csg import tolerances

__all__ = [
    "Disc",
    "Interval",
    "TWO_PI",
    "arc_around",
    "arc_inside",
    "arc_integral",
    "cos_from_at_most",
    "cos_at_least",
    "cos_at_most",
    "interval_complement",
    "interval_intersection",
    "interval_length",
    "rectangles",
    "region_area",
    "same_circle",
    "sin_at_least",
    "sin_at_most",
    "unique_circles",
]

TWO_PI = 2.0 * math.pi

Interval = tuple[float, float]
Disc = tuple[float, float, float]
"""A circle in the plane: centre u, centre v, radius."""


def interval_intersection(a: Sequence[Interval], b: Sequence[Interval]) -> list[Interval]:
    """The intersection of two sorted lists of disjoint intervals."""
    out: list[Interval] = []
    i = j = 0
    while i < len(a) and j < len(b):
        lo = max(a[i][0], b[j][0])
        hi = min(a[i][1], b[j][1])
        if lo < hi:
            out.append((lo, hi))
        if a[i][1] < b[j][1]:
            i += 1
        else:
            j += 1
    return out


def interval_complement(a: Sequence[Interval], lo: float, hi: float) -> list[Interval]:
    """``[lo, hi]`` minus a sorted list of disjoint intervals."""
    out: list[Interval] = []
    start = lo
    for a0, a1 in a:
        if a0 > start:
            out.append((start, min(a0, hi)))
        start = max(start, a1)
        if start >= hi:
            break
    if start < hi:
        out.append((start, hi))
    return [iv for iv in out if iv[0] < iv[1]]


def interval_length(a: Iterable[Interval]) -> float:
    return sum(hi - lo for lo, hi in a)


def arc_around(centre: float, half: float) -> list[Interval]:
    """Angles in ``[0, 2 pi]`` within ``half`` of ``centre``."""
    if half >= math.pi:
        return [(0.0, TWO_PI)]
    if half <= 0.0:
        return []
    a = (centre - half) % TWO_PI
    b = a + 2.0 * half
    if b <= TWO_PI:
        return [(a, b)]
    return [(0.0, b - TWO_PI), (a, TWO_PI)]


def cos_from_at_most(phase: float, x: float) -> list[Interval]:
    """Angles ``theta`` with ``cos(theta - phase) <= x``."""
    if x >= 1.0:
        return [(0.0, TWO_PI)]
    return arc_around(phase + math.pi, math.pi - _acos(x))


def _acos(x: float) -> float:
    return math.acos(min(1.0, max(-1.0, x)))


def cos_at_least(x: float) -> list[Interval]:
    return arc_around(0.0, _acos(x)) if x > -1.0 else [(0.0, TWO_PI)]


def cos_at_most(x: float) -> list[Interval]:
    return arc_around(math.pi, math.pi - _acos(x)) if x < 1.0 else [(0.0, TWO_PI)]


def sin_at_least(x: float) -> list[Interval]:
    return arc_around(0.5 * math.pi, _acos(x)) if x > -1.0 else [(0.0, TWO_PI)]


def sin_at_most(x: float) -> list[Interval]:
    return arc_around(1.5 * math.pi, math.pi - _acos(x)) if x < 1.0 else [(0.0, TWO_PI)]


def arc_inside(k: Disc, other: Disc) -> list[Interval]:
    """Angles of circle ``k`` whose points lie inside the closed disc ``other``."""
    du, dv = other[0] - k[0], other[1] - k[1]
    d = math.hypot(du, dv)
    r, ro = k[2], other[2]
    if d >= r + ro or d + ro <= r:
        return []
    if d + r <= ro:
        return [(0.0, TWO_PI)]
    return arc_around(math.atan2(dv, du), _acos((r * r + d * d - ro * ro) / (2.0 * r * d)))


def _chord(disc: Disc, fixed: float, fixed_is_v: bool) -> list[Interval]:
    """The interval of a line ``v = fixed`` (or ``u = fixed``) inside a closed disc."""
    cu, cv, r = disc
    offset = fixed - (cv if fixed_is_v else cu)
    h2 = r * r - offset * offset
    if h2 <= 0.0:
        return []
    h = math.sqrt(h2)
    centre = cu if fixed_is_v else cv
    return [(centre - h, centre + h)]


def same_circle(a: Disc, b: Disc) -> bool:
    return all(abs(x - y) <= tolerances.LENGTH for x, y in zip(a, b))


def unique_circles(discs: Iterable[Disc]) -> list[Disc]:
    out: list[Disc] = []
    for d in discs:
        if not any(same_circle(d, e) for e in out):
            out.append(d)
    return out


def arc_integral(k: Disc, arcs: Iterable[Interval]) -> float:
    """``1/2 * integral of (u dv - v du)`` over the given arcs of circle ``k``, walked anticlockwise."""
    cu, cv, r = k
    total = 0.0
    for a, b in arcs:
        total += r * r * (b - a) + r * cu * (math.sin(b) - math.sin(a)) - r * cv * (math.cos(b) - math.cos(a))
    return 0.5 * total


def _rectangle_area(u: Interval, v: Interval, discs: list[Disc], holes: list[Disc]) -> float:
    """Area of a finite rectangle intersected with discs and with the outsides of holes."""
    mu, mv = 0.5 * (u[0] + u[1]), 0.5 * (v[0] + v[1])  # centre the frame: less cancellation
    u0, u1, v0, v1 = u[0] - mu, u[1] - mu, v[0] - mv, v[1] - mv
    discs = [(d[0] - mu, d[1] - mv, d[2]) for d in discs]
    holes = [(d[0] - mu, d[1] - mv, d[2]) for d in holes if _touches_rectangle(d, u, v)]
    if not discs and not holes:
        return (u1 - u0) * (v1 - v0)

    def edge(fixed: float, lo: float, hi: float, fixed_is_v: bool) -> float:
        allowed = [(lo, hi)]
        for d in discs:
            allowed = interval_intersection(allowed, _chord(d, fixed, fixed_is_v))
        for h in holes:
            allowed = interval_intersection(allowed, interval_complement(_chord(h, fixed, fixed_is_v), lo, hi))
        return interval_length(allowed)

    area = 0.5 * (-v0 * edge(v0, u0, u1, True) + v1 * edge(v1, u0, u1, True))
    area += 0.5 * (u1 * edge(u1, v0, v1, False) - u0 * edge(u0, v0, v1, False))

    for k in discs + holes:
        cu, cv, r = k
        arcs = interval_intersection(cos_at_least((u0 - cu) / r), cos_at_most((u1 - cu) / r))
        arcs = interval_intersection(arcs, sin_at_least((v0 - cv) / r))
        arcs = interval_intersection(arcs, sin_at_most((v1 - cv) / r))
        for d in discs:
            if d is not k:
                arcs = interval_intersection(arcs, arc_inside(k, d))
        for h in holes:
            if h is not k:
                arcs = interval_intersection(arcs, interval_complement(arc_inside(k, h), 0.0, TWO_PI))
        contribution = arc_integral(k, arcs)
        area += contribution if any(k is d for d in discs) else -contribution
    return max(area, 0.0)


def _touches_rectangle(d: Disc, u: Interval, v: Interval) -> bool:
    nu = min(max(d[0], u[0]), u[1])
    nv = min(max(d[1], v[0]), v[1])
    return (nu - d[0]) ** 2 + (nv - d[1]) ** 2 < d[2] * d[2]


def region_area(
    u: Interval,
    v: Interval,
    discs: Iterable[Disc] = (),
    holes: Iterable[Disc] = (),
    u_bands: Iterable[Interval] = (),
    v_bands: Iterable[Interval] = (),
) -> float:
    """Area of ``u x v`` inside every disc, outside every hole, and outside every band.

    Args:
        u, v: the rectangle's closed intervals; bounds may be infinite.
        discs: circles the region lies inside.
        holes: circles the region lies outside of.
        u_bands, v_bands: open intervals of u (or v) that the region excludes.

    Returns:
        The area, or ``math.inf`` when the region is unbounded with positive area.
    """
    pieces = rectangles(u, v, discs, holes, u_bands, v_bands)
    if pieces is None:
        return 0.0
    rects, discs, holes = pieces
    if not all(math.isfinite(x) for a, b in rects for x in (*a, *b)):
        return math.inf
    return sum(_rectangle_area(a, b, discs, holes) for a, b in rects)


def rectangles(
    u: Interval,
    v: Interval,
    discs: Iterable[Disc],
    holes: Iterable[Disc],
    u_bands: Iterable[Interval],
    v_bands: Iterable[Interval],
) -> tuple[list[tuple[Interval, Interval]], list[Disc], list[Disc]] | None:
    """The region's rectangles once the discs' extents and the bands are taken out, with its distinct
    discs and holes; None when nothing is left (a disc that is also a hole leaves nothing)."""
    discs = unique_circles(discs)
    holes = unique_circles(holes)
    if any(same_circle(d, h) for d in discs for h in holes):
        return None
    u0, u1 = u
    v0, v1 = v
    for cu, cv, r in discs:
        u0, u1 = max(u0, cu - r), min(u1, cu + r)
        v0, v1 = max(v0, cv - r), min(v1, cv + r)
    if u0 >= u1 or v0 >= v1:
        return None
    us = interval_complement(sorted(u_bands), u0, u1)
    vs = interval_complement(sorted(v_bands), v0, v1)
    if not us or not vs:
        return None
    return [(a, b) for a in us for b in vs], discs, holes
