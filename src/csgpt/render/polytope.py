"""Convex regions of plane half-spaces: their corners, bounding box and volume (numpy only).

A region ``n_i . x <= h_i`` (``i = 1..m``) has its corners where three of its planes meet and
every other half-space holds. The corners give the bounding box; the volume is the sum over the
faces of ``area * (h_i - n_i . c) / 3`` for a point ``c`` inside, each face the corners on its
plane in angular order. An unbounded region is cut at a far box (:data:`FAR`) first, and a side
that reaches it is infinite. Used to frame and draw cells cut by tilted planes, and to tell how
much of a box its tilted planes keep.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from csgpt.csg import tolerances
from csgpt.csg.cells import Halfspace
from csgpt.csg.surfaces import AxisPlane, Plane

__all__ = ["FAR", "Region", "corners", "region_box", "region_of", "region_volume"]

FAR = 1e7
"""Where an unbounded region is cut (mm): beyond any number a script may hold (``1e6``)."""

Region = tuple[NDArray[np.float64], NDArray[np.float64]]
"""``(normals, offsets)``: the half-spaces ``normals @ x <= offsets``, normals of unit length."""


def region_of(halfspaces: Sequence[Halfspace]) -> Region:
    """The region of the plane half-spaces among ``halfspaces`` (axis and general planes; others are left out)."""
    normals, offsets = [], []
    seen: set[tuple[float, ...]] = set()
    for h in halfspaces:
        s = h.surface
        if isinstance(s, AxisPlane):
            n = np.zeros(3)
            n[s.axis] = 1.0
            offset = s.offset
        elif isinstance(s, Plane):
            n = np.array([s.a, s.b, s.c], dtype=float)
            length = float(np.linalg.norm(n))
            n, offset = n / length, s.d / length
        else:
            continue
        # ``-S`` keeps n.x < offset; ``+S`` keeps -n.x < -offset
        n, offset = (n, offset) if h.sense < 0 else (-n, -offset)
        key = (*np.round(n, 12), round(offset, 9))
        if key not in seen:  # a face counted twice would count its volume twice
            seen.add(key)
            normals.append(n)
            offsets.append(offset)
    return np.array(normals, dtype=float).reshape(-1, 3), np.array(offsets, dtype=float)


def _with_far_box(region: Region) -> Region:
    normals, offsets = region
    far = np.vstack([np.eye(3), -np.eye(3)])
    return np.vstack([normals, far]), np.concatenate([offsets, np.full(6, FAR)])


def corners(region: Region) -> NDArray[np.float64]:
    """The corners of the region cut at the far box, ``(k, 3)``; none when it is empty."""
    normals, offsets = _with_far_box(region)
    triples = np.array(list(itertools.combinations(range(len(normals)), 3)), dtype=np.int64)
    a = normals[triples]
    det = np.linalg.det(a)
    ok = np.abs(det) > 1e-12
    points = np.linalg.solve(a[ok], offsets[triples[ok]][..., None])[..., 0]
    slack = 1e-9 * (1.0 + np.abs(points).max(axis=1, initial=0.0))  # round-off only: a corner just outside is out
    inside = np.all(points @ normals.T <= offsets + slack[:, None], axis=1)
    return np.asarray(points[inside], dtype=float)


def region_box(region: Region) -> tuple[tuple[float, float], ...]:
    """The region's bounding box on x, y and z (infinite where it is unbounded; ``lo > hi`` when empty)."""
    points = corners(region)
    if len(points) == 0:
        return ((math.inf, -math.inf),) * 3
    lo, hi = points.min(axis=0), points.max(axis=0)
    reach = FAR * (1.0 - 1e-9)
    return tuple((-math.inf if a <= -reach else float(a), math.inf if b >= reach else float(b)) for a, b in zip(lo, hi))


def region_volume(region: Region) -> float:
    """The region's volume (mm^3): ``inf`` when it is unbounded, 0 when it is empty or flat."""
    if not all(math.isfinite(x) for side in region_box(region) for x in side):
        return math.inf
    normals, offsets = region
    points = corners(region)
    if len(points) < 4:
        return 0.0
    centre = points.mean(axis=0)
    volume = 0.0
    for n, h in zip(normals, offsets):
        on = points[np.abs(points @ n - h) <= tolerances.LENGTH * (1.0 + abs(h))]
        if len(on) < 3:
            continue
        u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        flat = np.column_stack([(on - on.mean(axis=0)) @ u, (on - on.mean(axis=0)) @ v])
        ring = flat[np.argsort(np.arctan2(flat[:, 1], flat[:, 0]))]
        x, y = ring[:, 0], ring[:, 1]
        area = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
        volume += area * (h - float(n @ centre)) / 3.0
    return volume
