"""Where a cell with tilted planes changes the shape of its cross-sections along an axis.

Sliced across an axis, a tilted plane is a line that moves as the slice moves. The area of the
cross-section is smooth in the slice's position except where the slice passes a corner of the
cell's boundary or is tangent to one of its edges. Those positions are the breakpoints of the
volume integral (between them Gauss-Legendre converges fast) and, beyond the last of them, the
cross-section keeps its shape, which is what tells a bounded cell from an unbounded one:

- corners where three planes meet (the polytope's corners);
- points where the line of two planes meets a cylinder;
- the line of two planes lying in a slice (constant along the axis);
- a tilted plane tangent to a cylinder along the axis, or through the line where two such
  cylinders meet;
- a tilted plane parallel to a cylinder across the axis, meeting it along lines.
"""

from __future__ import annotations

import math
from functools import lru_cache
from itertools import combinations

from csgpt.csg import tolerances
from csgpt.csg.aligned import AlignedCell, Circle
from csgpt.csg.surfaces import other_axes

__all__ = ["fixed_corners", "tilted_events"]

Vector = tuple[float, float, float]
_PARALLEL = 1e-12


def _cross(a: Vector, b: Vector) -> Vector:
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


def _dot(a: Vector, b: Vector) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _planes(cell: AlignedCell) -> list[tuple[Vector, float]]:
    """The cell's planes as ``(n, d)`` of ``n . x <= d``: its axis planes and its tilted planes."""
    return [((a, b, c), d) for a, b, c, d in cell.plane_rows]


def _near(cell: AlignedCell, p: Vector) -> bool:
    """Whether a point lies in the closed cell, within a loose tolerance."""
    tol = 1e3 * tolerances.LENGTH * (1.0 + max(abs(x) for x in p))
    for n, d in _planes(cell):
        if _dot(n, p) - d > tol:
            return False
    for inside, circles in ((True, cell.inside), (False, cell.outside)):
        for c in circles:
            u, v = other_axes(c.axis)
            dist = math.hypot(p[u] - c.cu, p[v] - c.cv)
            if (inside and dist > c.r + tol) or (not inside and dist < c.r - tol):
                return False
    return True


def _line_meets_cylinder(p0: Vector, w: Vector, c: Circle) -> list[Vector]:
    u, v = other_axes(c.axis)
    a = w[u] * w[u] + w[v] * w[v]
    if a <= _PARALLEL:
        return []
    fu, fv = p0[u] - c.cu, p0[v] - c.cv
    b = fu * w[u] + fv * w[v]
    disc = b * b - a * (fu * fu + fv * fv - c.r * c.r)
    if disc < 0.0:
        return []
    h = math.sqrt(disc)
    return [(p0[0] + s * w[0], p0[1] + s * w[1], p0[2] + s * w[2]) for s in ((-b - h) / a, (-b + h) / a)]


def _circle_meets_circle(a: Circle, b: Circle) -> list[tuple[float, float]]:
    du, dv = b.cu - a.cu, b.cv - a.cv
    d = math.hypot(du, dv)
    if d <= 0.0 or d > a.r + b.r or d < abs(a.r - b.r):
        return []
    along = (a.r * a.r - b.r * b.r + d * d) / (2.0 * d)
    h = math.sqrt(max(a.r * a.r - along * along, 0.0))
    mu, mv = a.cu + along * du / d, a.cv + along * dv / d
    return [(mu - h * dv / d, mv + h * du / d), (mu + h * dv / d, mv - h * du / d)]


@lru_cache(maxsize=4096)
def tilted_events(cell: AlignedCell, axis: int) -> tuple[float, ...]:
    """Positions along ``axis`` where the cross-sections of a cell with tilted planes change shape (sorted)."""
    if not cell.tilted:
        return ()
    values = [p[axis] for p in cell.corners()]
    planes = _planes(cell)
    for (n1, d1), (n2, d2) in combinations(planes, 2):
        w = _cross(n1, n2)
        ww = _dot(w, w)
        if ww <= _PARALLEL:
            continue
        a, b = _cross(n2, w), _cross(w, n1)
        p0 = tuple((d1 * a[i] + d2 * b[i]) / ww for i in range(3))
        if abs(w[axis]) <= _PARALLEL * math.sqrt(ww):
            values.append(p0[axis])
        for c in cell.cylinders:
            values += [p[axis] for p in _line_meets_cylinder(p0, w, c) if _near(cell, p)]  # type: ignore[arg-type]
    u, v = other_axes(axis)
    along = [c for c in cell.cylinders if c.axis == axis]
    for t in cell.tilted:
        nk, rho = t.n[axis], math.hypot(t.n[u], t.n[v])
        if abs(nk) > _PARALLEL:
            for c in along:
                centre = t.n[u] * c.cu + t.n[v] * c.cv
                values += [(t.d - centre - c.r * rho) / nk, (t.d - centre + c.r * rho) / nk]
            for c1, c2 in combinations(along, 2):
                values += [(t.d - t.n[u] * q[0] - t.n[v] * q[1]) / nk for q in _circle_meets_circle(c1, c2)]
        for c in cell.cylinders:
            if c.axis == axis:
                continue
            values += [c.centre_on(axis) - c.r, c.centre_on(axis) + c.r]
            if abs(t.n[c.axis]) <= _PARALLEL:  # parallel to the cylinder: they meet along lines
                # The plane's trace in the cylinder's cross-section is the line n_u x_u + n_v x_v = d:
                # through the point q nearest the centre, along w.
                cu, cv = other_axes(c.axis)
                nu, nv = t.n[cu], t.n[cv]
                off = (t.d - nu * c.cu - nv * c.cv) / (nu * nu + nv * nv)
                foot, along_line = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
                foot[cu], foot[cv] = c.cu + off * nu, c.cv + off * nv
                along_line[cu], along_line[cv] = -nv, nu
                line = (foot[0], foot[1], foot[2]), (along_line[0], along_line[1], along_line[2])
                values += [x[axis] for x in _line_meets_cylinder(*line, c)]
    lo, hi = cell.box[axis]
    return tuple(sorted({x for x in values if math.isfinite(x) and lo - 1.0 <= x <= hi + 1.0}))


@lru_cache(maxsize=4096)
def fixed_corners(cell: AlignedCell, axis: int) -> tuple[tuple[float, float], ...]:
    """Corners, in the cross-sections across ``axis``, of the lines of the tilted planes parallel to it.

    Those lines stay put from slice to slice; a band of a cylinder across the axis changes the
    cross-section's shape where its edge passes one of these corners: where two of the lines (or a
    line and an axis plane) meet, or a line meets a circle of a cylinder along the axis.
    """
    u, v = other_axes(axis)
    lines = [(t.n[u], t.n[v], t.d) for t in cell.tilted if t.n[axis] == 0.0]
    if not lines:
        return ()
    edges = list(lines)
    edges += [(1.0, 0.0, x) for x in cell.planes[u] if math.isfinite(x)]
    edges += [(0.0, 1.0, x) for x in cell.planes[v] if math.isfinite(x)]
    found: list[tuple[float, float]] = []
    for i, (a1, b1, c1) in enumerate(lines):
        for a2, b2, c2 in edges[i + 1 :]:
            det = a1 * b2 - a2 * b1
            if abs(det) > _PARALLEL:
                found.append(((c1 * b2 - c2 * b1) / det, (a1 * c2 - a2 * c1) / det))
        for c in cell.cylinders:
            if c.axis != axis:
                continue
            # The line a u + b v = c nearest the centre, then along it.
            norm2 = a1 * a1 + b1 * b1
            off = (c1 - a1 * c.cu - b1 * c.cv) / norm2
            foot = (c.cu + off * a1, c.cv + off * b1)
            h2 = c.r * c.r - off * off * norm2
            if h2 >= 0.0:
                h = math.sqrt(h2 / norm2)
                found += [(foot[0] - h * b1, foot[1] + h * a1), (foot[0] + h * b1, foot[1] - h * a1)]
    return tuple(found)
