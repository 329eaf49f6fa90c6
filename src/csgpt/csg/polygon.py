"""Exact area of a convex polygon inside some discs and outside some holes.

Where a cell has tilted planes, its cross-section is no longer a rectangle: each tilted plane
cuts it along a line. The region is then a rectangle clipped by half-planes (a convex polygon),
inside discs, outside holes and outside bands, and its area is again the boundary integral of
Green's theorem (see :mod:`csgpt.csg.area`): pieces of polygon edges that lie inside every disc
and outside every hole, and arcs of circles that lie inside the polygon and the other circles.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from itertools import combinations

from csgpt.csg import tolerances
from csgpt.csg.area import (
    TWO_PI,
    Disc,
    Interval,
    arc_inside,
    arc_integral,
    cos_from_at_most,
    interval_complement,
    interval_intersection,
    interval_length,
    rectangles,
    region_area,
)

__all__ = ["Line", "Point", "clip", "polygon_region_area"]

Line = tuple[float, float, float]
"""The half-plane ``a u + b v <= c``."""

Point = tuple[float, float]


def clip(polygon: Sequence[Point], line: Line) -> list[Point]:
    """The convex polygon (vertices anticlockwise) cut by a half-plane (Sutherland-Hodgman)."""
    a, b, c = line
    out: list[Point] = []
    n = len(polygon)
    for i in range(n):
        p, q = polygon[i], polygon[(i + 1) % n]
        fp, fq = a * p[0] + b * p[1] - c, a * q[0] + b * q[1] - c
        if fp <= 0.0:
            out.append(p)
        if (fp < 0.0 < fq) or (fq < 0.0 < fp):
            s = fp / (fp - fq)
            out.append((p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])))
    return out


def _shoelace(polygon: Sequence[Point]) -> float:
    n = len(polygon)
    return 0.5 * sum(
        polygon[i][0] * polygon[(i + 1) % n][1] - polygon[(i + 1) % n][0] * polygon[i][1] for i in range(n)
    )


def _segment_inside(p: Point, d: Point, disc: Disc) -> list[Interval]:
    """The parameters ``s`` in ``[0, 1]`` where ``p + s d`` lies in the closed disc."""
    cu, cv, r = disc
    wu, wv = p[0] - cu, p[1] - cv
    a = d[0] * d[0] + d[1] * d[1]
    b = wu * d[0] + wv * d[1]
    c = wu * wu + wv * wv - r * r
    disc2 = b * b - a * c
    if a <= 0.0 or disc2 <= 0.0:
        return []
    h = math.sqrt(disc2)
    lo, hi = max(0.0, (-b - h) / a), min(1.0, (-b + h) / a)
    return [(lo, hi)] if lo < hi else []


def _polygon_area(polygon: Sequence[Point], discs: list[Disc], holes: list[Disc]) -> float:
    """Area of a bounded convex polygon (anticlockwise) inside the discs and outside the holes."""
    mu = sum(p[0] for p in polygon) / len(polygon)  # centre the frame: less cancellation
    mv = sum(p[1] for p in polygon) / len(polygon)
    polygon = [(p[0] - mu, p[1] - mv) for p in polygon]
    discs = [(d[0] - mu, d[1] - mv, d[2]) for d in discs]
    holes = [(d[0] - mu, d[1] - mv, d[2]) for d in holes]
    if not discs and not holes:
        return max(_shoelace(polygon), 0.0)
    n = len(polygon)
    area = 0.0
    edges = []
    for i in range(n):
        p, q = polygon[i], polygon[(i + 1) % n]
        d = (q[0] - p[0], q[1] - p[1])
        length = math.hypot(*d)
        if length <= 0.0:
            continue
        edges.append((p, d, length))
        allowed: list[Interval] = [(0.0, 1.0)]
        for k in discs:
            allowed = interval_intersection(allowed, _segment_inside(p, d, k))
        for h in holes:
            allowed = interval_intersection(allowed, interval_complement(_segment_inside(p, d, h), 0.0, 1.0))
        # On a line, u dv - v du is the constant p x d.
        area += 0.5 * (p[0] * d[1] - p[1] * d[0]) * interval_length(allowed)
    for k in discs + holes:
        cu, cv, r = k
        arcs: list[Interval] = [(0.0, TWO_PI)]
        for p, d, length in edges:
            # Inside means left of the edge: d x (point - p) >= 0, i.e. cos(theta - phase) <= x.
            phase = math.atan2(-d[0], d[1])
            x = (d[0] * (cv - p[1]) - d[1] * (cu - p[0])) / (r * length)
            arcs = interval_intersection(arcs, cos_from_at_most(phase, x))
            if not arcs:
                break
        for other in discs:
            if other is not k and arcs:
                arcs = interval_intersection(arcs, arc_inside(k, other))
        for other in holes:
            if other is not k and arcs:
                arcs = interval_intersection(arcs, interval_complement(arc_inside(k, other), 0.0, TWO_PI))
        contribution = arc_integral(k, arcs)
        area += contribution if any(k is d for d in discs) else -contribution
    return max(area, 0.0)


def _feature_box(u: Interval, v: Interval, lines: Sequence[Line], circles: Sequence[Disc]) -> tuple[Interval, Interval]:
    """A finite box holding every corner that the lines, the finite bounds and the circles can make."""
    edges = list(lines)
    edges += [(1.0, 0.0, x) for x in u if math.isfinite(x)] + [(0.0, 1.0, x) for x in v if math.isfinite(x)]
    us = [x for x in u if math.isfinite(x)]
    vs = [x for x in v if math.isfinite(x)]
    for cu, cv, r in circles:
        us += [cu - r, cu + r]
        vs += [cv - r, cv + r]
    for (a1, b1, c1), (a2, b2, c2) in combinations(edges, 2):
        det = a1 * b2 - a2 * b1
        if abs(det) > 1e-12 * (math.hypot(a1, b1) * math.hypot(a2, b2)):
            us.append((c1 * b2 - c2 * b1) / det)
            vs.append((a1 * c2 - a2 * c1) / det)
    for a, b, c in lines:  # where a line crosses the axes, for lines parallel to every other
        if a != 0.0:
            us.append(c / a)
        if b != 0.0:
            vs.append(c / b)
    lo_u, hi_u = (min(us), max(us)) if us else (0.0, 0.0)
    lo_v, hi_v = (min(vs), max(vs)) if vs else (0.0, 0.0)
    margin = 1.0 + 1e-3 * max(hi_u - lo_u, hi_v - lo_v)
    return (lo_u - margin, hi_u + margin), (lo_v - margin, hi_v + margin)


def polygon_region_area(
    u: Interval,
    v: Interval,
    lines: Iterable[Line],
    discs: Iterable[Disc] = (),
    holes: Iterable[Disc] = (),
    u_bands: Iterable[Interval] = (),
    v_bands: Iterable[Interval] = (),
) -> float:
    """Area of ``u x v`` inside every half-plane ``a u + b v <= c``, every disc, outside every hole and band.

    Returns:
        The area, or ``math.inf`` when the region is unbounded with positive area.
    """
    lines = [ln for ln in lines if ln[0] != 0.0 or ln[1] != 0.0 or ln[2] < 0.0]
    if any(a == 0.0 and b == 0.0 for a, b, _ in lines):
        return 0.0  # 0 <= c < 0
    if not lines:
        return region_area(u, v, discs, holes, u_bands, v_bands)
    pieces = rectangles(u, v, discs, holes, u_bands, v_bands)
    if pieces is None:
        return 0.0
    rects, discs, holes = pieces
    total = 0.0
    for a, b in rects:
        finite = all(math.isfinite(x) for x in (*a, *b))
        box_u, box_v = (a, b) if finite else _feature_box(a, b, lines, discs + holes)
        lo_u, hi_u = max(a[0], box_u[0]), min(a[1], box_u[1])
        lo_v, hi_v = max(b[0], box_v[0]), min(b[1], box_v[1])
        if lo_u >= hi_u or lo_v >= hi_v:
            continue
        polygon: list[Point] = [(lo_u, lo_v), (hi_u, lo_v), (hi_u, hi_v), (lo_u, hi_v)]
        for line in lines:
            polygon = clip(polygon, line)
            if len(polygon) < 3:
                break
        if len(polygon) < 3:
            continue
        area = _polygon_area(polygon, discs, holes)
        if area <= tolerances.AREA:
            continue
        escapes = not finite and any(
            (x[0] <= box_u[0] and a[0] < box_u[0])
            or (x[0] >= box_u[1] and a[1] > box_u[1])
            or (x[1] <= box_v[0] and b[0] < box_v[0])
            or (x[1] >= box_v[1] and b[1] > box_v[1])
            for x in polygon
        )
        if escapes:
            return math.inf
        total += area
    return total
