"""The area of a tilted plane's patch that lies in a cell: where two cells meet on a tilted plane.

The patch is projected along the axis its normal leans on most. The projection maps the plane
onto the two other axes with the area scaled by ``|n_m|``: the cell's planes become lines there,
its cylinders along that axis circles, and a cylinder across it that runs parallel to the plane
a band; the area is then exact (:func:`csgpt.csg.polygon.polygon_region_area`). A cylinder that
crosses the plane obliquely meets it in an ellipse; then the patch is swept along one axis and
the length of each line in it integrated.
"""

from __future__ import annotations

import math

from csgpt.csg import tolerances
from csgpt.csg.aligned import AlignedCell, Circle
from csgpt.csg.area import Disc, Interval, interval_complement, interval_intersection, interval_length
from csgpt.csg.polygon import Line, polygon_region_area
from csgpt.csg.polytope import FAR, Tilt, corners
from csgpt.csg.quadrature import integrate
from csgpt.csg.surfaces import other_axes
from csgpt.csg.work import spend

__all__ = ["plane_patch"]

_PARALLEL = 1e-12


def _roots(a: float, b: float, c: float) -> Interval | None:
    """Where ``a s^2 + b s + c <= 0`` for ``a > 0``: an interval, or None."""
    disc = b * b - 4.0 * a * c
    if disc <= 0.0:
        return None
    h = math.sqrt(disc)
    return (-b - h) / (2.0 * a), (-b + h) / (2.0 * a)


def plane_patch(cell: AlignedCell, plane: Tilt) -> float:
    """Area (mm^2) of the part of the tilted plane ``plane.n . x = plane.d`` that lies in the closed cell.

    Returns:
        The area, or ``math.inf`` when the patch is unbounded with positive area.
    """
    n, d = plane.n, plane.d
    m = max(range(3), key=lambda i: abs(n[i]))
    u, v = other_axes(m)
    # On the plane, x_m = alpha + bu u + bv v.
    alpha, bu, bv = d / n[m], -n[u] / n[m], -n[v] / n[m]
    lines: list[Line] = []
    lo_m, hi_m = cell.planes[m]
    if math.isfinite(hi_m):
        lines.append((bu, bv, hi_m - alpha))
    if math.isfinite(lo_m):
        lines.append((-bu, -bv, alpha - lo_m))
    for t in cell.tilted:
        lines.append((t.n[u] + t.n[m] * bu, t.n[v] + t.n[m] * bv, t.d - t.n[m] * alpha))
    ub, vb = list(cell.planes[u]), list(cell.planes[v])
    bands: dict[int, list[Interval]] = {u: [], v: []}
    discs: list[Disc] = []
    holes: list[Disc] = []
    oblique: list[tuple[bool, Circle]] = []
    for inside, circles in ((True, cell.inside), (False, cell.outside)):
        for c in circles:
            if c.axis == m:
                (discs if inside else holes).append((c.cu, c.cv, c.r))
                continue
            # Along u (or v): a condition on the other one, w, through x_m; exact when x_m ignores c's axis.
            slope_along = bu if c.axis == u else bv
            if abs(slope_along) > _PARALLEL:
                oblique.append((inside, c))
                continue
            w = v if c.axis == u else u
            slope = bv if w == v else bu
            cw, cm = c.centre_on(w), c.centre_on(m)
            # (w - cw)^2 + (alpha + slope w - cm)^2 <= r^2
            k = alpha - cm
            span = _roots(1.0 + slope * slope, 2.0 * (slope * k - cw), cw * cw + k * k - c.r * c.r)
            if inside:
                if span is None:
                    return 0.0
                bounds = ub if w == u else vb
                bounds[0], bounds[1] = max(bounds[0], span[0]), min(bounds[1], span[1])
            elif span is not None:
                bands[w].append(span)
    scale = 1.0 / abs(n[m])
    if oblique:
        return scale * _swept(cell, plane, (m, u, v), (alpha, bu, bv), lines, (ub, vb), discs, holes, bands, oblique)
    area = polygon_region_area((ub[0], ub[1]), (vb[0], vb[1]), lines, discs, holes, bands[u], bands[v])
    return area * scale


def _swept(
    cell: AlignedCell,
    plane: Tilt,
    axes: tuple[int, int, int],
    affine: tuple[float, float, float],
    lines: list[Line],
    bounds: tuple[list[float], list[float]],
    discs: list[Disc],
    holes: list[Disc],
    bands: dict[int, list[Interval]],
    oblique: list[tuple[bool, Circle]],
) -> float:
    """The projected patch's area by integrating, along u, the length in v of each line through it."""
    m, u, v = axes
    alpha, bu, bv = affine
    flat = cell.rows + ((*plane.n, plane.d), (-plane.n[0], -plane.n[1], -plane.n[2], -plane.d))
    points = corners(flat)
    if not len(points):
        return 0.0
    if float(abs(points).max()) >= 0.5 * FAR:
        return math.inf  # the patch runs out to the far box
    lo, hi = max(float(points[:, u].min()), bounds[0][0]), min(float(points[:, u].max()), bounds[0][1])
    box_v = max(float(points[:, v].min()), bounds[1][0]), min(float(points[:, v].max()), bounds[1][1])

    def quadratic(c: Circle, uu: float) -> tuple[float, float, float]:
        """``A v^2 + B v + C`` of the cylinder's condition on the line at ``uu``."""
        k = alpha + bu * uu - c.centre_on(m)
        if c.axis == u:  # (v - cv)^2 + (x_m - cm)^2
            cv = c.centre_on(v)
            return 1.0 + bv * bv, 2.0 * (bv * k - cv), cv * cv + k * k - c.r * c.r
        cu = c.centre_on(u)  # along v: (u - cu)^2 + (x_m - cm)^2
        return bv * bv, 2.0 * bv * k, (uu - cu) ** 2 + k * k - c.r * c.r

    def length(uu: float) -> float:
        spend(1 + len(lines) + len(discs) + len(holes) + len(oblique))
        if any(a0 < uu < a1 for a0, a1 in bands[u]):
            return 0.0
        v0, v1 = box_v
        for a, b, c in lines:
            if abs(b) <= _PARALLEL:
                if a * uu > c + tolerances.LENGTH:
                    return 0.0
            elif b > 0:
                v1 = min(v1, (c - a * uu) / b)
            else:
                v0 = max(v0, (c - a * uu) / b)
        allowed: list[Interval] = [(v0, v1)] if v0 < v1 else []
        for cu, cv, r in discs:
            h2 = r * r - (uu - cu) ** 2
            chord = [(cv - math.sqrt(h2), cv + math.sqrt(h2))] if h2 > 0.0 else []
            allowed = interval_intersection(allowed, chord)
        for hu, hv, hr in holes:
            h2 = hr * hr - (uu - hu) ** 2
            if h2 > 0.0:
                hole = [(hv - math.sqrt(h2), hv + math.sqrt(h2))]
                allowed = interval_intersection(allowed, interval_complement(hole, v0, v1))
        for inside, cylinder in oblique:
            a, b, cc = quadratic(cylinder, uu)
            span = _roots(a, b, cc) if a > 0.0 else (None if cc > 0.0 else (v0, v1))
            chord = [span] if span is not None else []
            allowed = interval_intersection(allowed, chord if inside else interval_complement(chord, v0, v1))
        if bands[v]:
            allowed = interval_intersection(allowed, interval_complement(sorted(bands[v]), v0, v1))
        return interval_length(allowed)

    breaks: list[float] = [float(x) for x in points[:, u]]
    for c in cell.cylinders:
        if c.axis != u:
            breaks += [c.centre_on(u) - c.r, c.centre_on(u) + c.r]
    return integrate(length, lo, hi, breaks)
