"""Convex polytopes given by half-spaces ``n . x <= d``: their corners and bounding boxes.

A cell's planes, tilted ones included, bound a convex polytope; with the slabs that its inside
cylinders keep it in, that polytope holds the cell. Its corners are the points where three of
the planes meet and every half-space holds; the polytope is first closed by a far box, so that
an unbounded one has corners too, and a coordinate on that box means "unbounded this way".
A bounded polytope's volume is exact from its corners: by the divergence theorem, the sum over
its faces of ``area * height / 3``, the height taken from a point inside.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations

import numpy as np
from numpy.typing import NDArray

from csgpt.csg import tolerances

__all__ = ["FAR", "Tilt", "clear_corners", "corners", "polytope_box", "polytope_volume"]

FAR = 1e9
"""Half the side of the box that closes an unbounded polytope (mm): beyond any part's size."""

Box = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
HalfSpaces = tuple[tuple[float, float, float, float], ...]
"""Rows ``(nx, ny, nz, d)`` of ``n . x <= d``."""


@dataclass(frozen=True, slots=True)
class Tilt:
    """The half-space ``n . x <= d`` of a plane that is not perpendicular to an axis; ``n`` is a unit vector."""

    n: tuple[float, float, float]
    d: float

    def evaluate(self, point: Sequence[float]) -> float:
        """``n . x - d``: negative inside."""
        return self.n[0] * point[0] + self.n[1] * point[1] + self.n[2] * point[2] - self.d


@lru_cache(maxsize=64)
def _triples(n: int) -> NDArray[np.int64]:
    return np.array(list(combinations(range(n), 3)), dtype=np.int64).reshape(-1, 3)


def _cross(p: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise cross products (numpy's own ``cross`` costs more than the arithmetic at this size)."""
    out = np.empty_like(p)
    out[:, 0] = p[:, 1] * q[:, 2] - p[:, 2] * q[:, 1]
    out[:, 1] = p[:, 2] * q[:, 0] - p[:, 0] * q[:, 2]
    out[:, 2] = p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0]
    return out


@lru_cache(maxsize=4096)
def _corners(rows: HalfSpaces) -> NDArray[np.float64]:
    a = np.array([r[:3] for r in rows], dtype=float).reshape(-1, 3)
    b = np.array([r[3] for r in rows], dtype=float)
    triples = _triples(len(rows))
    if not len(triples):
        return np.zeros((0, 3))
    # Cramer's rule for every triple at once: x = (d1 (n2 x n3) + d2 (n3 x n1) + d3 (n1 x n2)) / det.
    n1, n2, n3 = a[triples[:, 0]], a[triples[:, 1]], a[triples[:, 2]]
    c23, c31, c12 = _cross(n2, n3), _cross(n3, n1), _cross(n1, n2)
    det = np.einsum("ij,ij->i", n1, c23)
    keep = np.abs(det) > 1e-10
    d = b[triples[keep]]
    points = (d[:, :1] * c23[keep] + d[:, 1:2] * c31[keep] + d[:, 2:] * c12[keep]) / det[keep, None]
    slack = points @ a.T - b
    scale = tolerances.LENGTH + 1e-12 * np.abs(points).max(axis=1, keepdims=True)
    found: NDArray[np.float64] = points[np.all(slack <= scale, axis=1)]
    return found


def clear_corners() -> None:
    """Forget the corners and boxes kept for the polytopes seen so far."""
    _corners.cache_clear()
    polytope_box.cache_clear()


def _closed(rows: HalfSpaces) -> HalfSpaces:
    far = tuple((s * (k == 0), s * (k == 1), s * (k == 2), FAR) for k in range(3) for s in (1.0, -1.0))
    return rows + far


def corners(rows: HalfSpaces) -> NDArray[np.float64]:
    """The corners of the polytope ``n . x <= d`` closed by the far box; none when it is empty."""
    return _corners(_closed(rows))


@lru_cache(maxsize=4096)
def polytope_box(rows: HalfSpaces) -> Box:
    """The polytope's bounding box; infinite bounds where it runs out to the far box, ``lo > hi`` when empty."""
    points = corners(rows)
    if not len(points):
        return (math.inf, -math.inf), (math.inf, -math.inf), (math.inf, -math.inf)
    lo, hi = points.min(axis=0), points.max(axis=0)

    def bound(x: float, sign: float) -> float:
        return sign * math.inf if abs(x) >= 0.5 * FAR else float(x)

    return (
        (bound(lo[0], -1.0), bound(hi[0], 1.0)),
        (bound(lo[1], -1.0), bound(hi[1], 1.0)),
        (bound(lo[2], -1.0), bound(hi[2], 1.0)),
    )


def polytope_volume(rows: HalfSpaces) -> float:
    """The volume of the polytope ``n . x <= d`` (mm^3): ``inf`` when it is unbounded, 0 when empty or flat."""
    found = corners(rows)
    if not len(found):
        return 0.0
    if float(np.abs(found).max()) >= 0.5 * FAR:
        return math.inf
    points = list(dict.fromkeys(tuple(round(x, 9) for x in p) for p in found.tolist()))
    if len(points) < 4:
        return 0.0
    centre = [sum(p[i] for p in points) / len(points) for i in range(3)]
    total = 0.0
    for nx, ny, nz, d in rows:
        height = d - (nx * centre[0] + ny * centre[1] + nz * centre[2])
        on = [p for p in points if abs(nx * p[0] + ny * p[1] + nz * p[2] - d) <= 10.0 * tolerances.LENGTH]
        if len(on) < 3 or height <= 0.0:
            continue
        # The face's corners in angular order about their mean (in a frame of the face), then its area.
        mean = [sum(p[i] for p in on) / len(on) for i in range(3)]
        rel = [(p[0] - mean[0], p[1] - mean[1], p[2] - mean[2]) for p in on]
        e1 = max(rel, key=lambda r: r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
        e2 = (ny * e1[2] - nz * e1[1], nz * e1[0] - nx * e1[2], nx * e1[1] - ny * e1[0])
        flat = sorted(
            ((r[0] * e1[0] + r[1] * e1[1] + r[2] * e1[2], r[0] * e2[0] + r[1] * e2[1] + r[2] * e2[2]) for r in rel),
            key=lambda q: math.atan2(q[1], q[0]),
        )
        twice = sum(p[0] * q[1] - q[0] * p[1] for p, q in zip(flat, [*flat[1:], flat[0]]))
        scale = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]  # e1 and e2 both have length |e1|
        total += abs(0.5 * twice / scale) * height / 3.0
    return total
