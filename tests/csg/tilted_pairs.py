"""Pairs of cells with tilted planes whose relation is known by construction.

Each construction builds two cells in one of the five relations of :mod:`tests.csg.pairs`
(touching, overlapping, disjoint, grazing, tangent) from the shapes real parts hold:

- ``wedge``: a box split by a tilted plane (both halves; with a hole the plane runs through,
  as GEOUNED's auxiliary planes do);
- ``chamfer``: a block with a chamfered edge next to another block;
- ``rotated``: two boxes turned about an axis, side by side, overlapping, apart, or meeting
  along an edge;
- ``near_parallel``: two half-boxes whose cutting planes differ by a small angle;
- ``rod``: a capped cylinder with a tilted end and a tilted plane tangent to its side.

Normals are rational directions (3-4-5 and the like) or GEOUNED's own, at millimetre sizes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.shapes import box, capped_cylinder, cylinder
from csgpt.csg.surfaces import Plane
from tests.csg.pairs import RELATIONS, LabelledPair

__all__ = ["generate_tilted_pairs"]

Vector = tuple[float, float, float]
Rng = np.random.Generator

# Directions in the plane of two axes: (p, q) for the unit vector (p, q) / |(p, q)|.
_IN_PLANE = ((1, 1), (3, 4), (4, 3), (1, 2), (2, 1), (5, 12), (0.823474, 0.567354), (1, -1), (3, -4))
_OBLIQUE = ((1, 1, 1), (1, 2, 2), (2, 3, 6), (1, -1, 2))


def _unit(v: Sequence[float]) -> Vector:
    n = math.sqrt(sum(x * x for x in v))
    return v[0] / n, v[1] / n, v[2] / n


def _in_plane(rng: Rng, oblique: bool = False) -> Vector:
    """A unit normal tilted in the plane of two axes (or, now and then, against all three)."""
    if oblique:
        p = _OBLIQUE[rng.integers(len(_OBLIQUE))]
        return _unit([p[i] * (1 if rng.integers(2) else -1) for i in range(3)])
    p, q = _IN_PLANE[rng.integers(len(_IN_PLANE))]
    axes = [(0, 1), (0, 2), (1, 2)][rng.integers(3)]
    v = [0.0, 0.0, 0.0]
    v[axes[0]], v[axes[1]] = p, q
    return _unit(v)


def _plane(n: Vector, d: float) -> Plane:
    return Plane(n[0], n[1], n[2], d)


def _through(n: Vector, point: Sequence[float]) -> Plane:
    return _plane(n, sum(a * b for a, b in zip(n, point)))


def _with(cell: Cell, *extra: Halfspace) -> Cell:
    return Cell(cell.halfspaces + extra)


def _box(rng: Rng, lo: Sequence[int] = (0, 0, 0), size: tuple[int, int] = (6, 30)) -> tuple[Cell, list[int], list[int]]:
    low = [int(x) for x in lo]
    high = [a + int(rng.integers(*size)) for a in low]
    return box(low, high), low, high


def _wedge(rng: Rng) -> tuple[Cell, Cell, str]:
    """Touching: a box cut in two by a tilted plane through it (with a hole the plane runs through)."""
    cell, lo, hi = _box(rng)
    centre = [0.5 * (a + b) for a, b in zip(lo, hi)]
    n = _in_plane(rng, oblique=bool(rng.integers(4) == 0))
    variant = "wedge"
    if rng.integers(2):
        # GEOUNED's way: the auxiliary plane holds the axis of the hole it separates.
        axis = int(np.argmin(np.abs(n)))
        u, v = [i for i in range(3) if i != axis]
        r = 0.2 * min(hi[u] - lo[u], hi[v] - lo[v])
        hole = cylinder(axis, (centre[u], centre[v]), r)
        cell = _with(cell, Halfspace(hole, 1))
        n = list(n)  # type: ignore[assignment]
        n[axis] = 0.0  # type: ignore[index]
        n = _unit(n)
        variant = "auxiliary"
    else:
        centre = [c + float(rng.uniform(-0.2, 0.2)) * (b - a) for c, a, b in zip(centre, lo, hi)]
    plane = _through(n, centre)
    return _with(cell, Halfspace(plane, -1)), _with(cell, Halfspace(plane, 1)), variant


def _chamfered(rng: Rng) -> tuple[Cell, list[int], list[int], int]:
    """A block whose top edge on its +x side is chamfered (x + z <= ...), the chamfer's size k."""
    cell, lo, hi = _box(rng, size=(8, 30))
    k = int(rng.integers(2, min(hi[0] - lo[0], hi[2] - lo[2]) - 1))
    chamfer = _plane(_unit((1, 0, 1)), (hi[0] + hi[2] - k) / math.sqrt(2.0))
    return _with(cell, Halfspace(chamfer, -1)), lo, hi, k


def _chamfer(rng: Rng, relation: str) -> tuple[Cell, Cell, str]:
    a, lo, hi, k = _chamfered(rng)
    if relation == "touching":  # against the +x face, which the chamfer leaves up to hi_z - k
        b = box((hi[0], lo[1], lo[2]), (hi[0] + 5, hi[1], hi[2] - k - int(rng.integers(0, 2))))
    elif relation == "overlapping":  # a block pushed into the chamfered corner's lower half
        b = box((hi[0] - 1, lo[1], lo[2]), (hi[0] + 4, hi[1], lo[2] + 1 + int(rng.integers(0, hi[2] - lo[2] - k))))
    elif relation == "disjoint":  # above the chamfer: x + z beyond it
        b = box((hi[0] - 1, lo[1], hi[2] + 1), (hi[0] + 4, hi[1], hi[2] + 5))
    elif relation == "grazing":  # on the chamfer's upper edge (x = hi_x - k, z = hi_z) only
        b = box((hi[0] - k, lo[1], hi[2]), (hi[0] + 3, hi[1], hi[2] + 4))
        b = _with(b, Halfspace(_plane(_unit((1, 0, -1)), (hi[0] - k - hi[2]) / math.sqrt(2.0)), 1))
    else:  # tangent: a rod along y lying on the chamfer face
        r = 1.0 + float(rng.integers(0, 3))
        s2 = math.sqrt(2.0)
        foot = (hi[0] - 0.5 * k, hi[2] - 0.5 * k)  # the middle of the chamfer face, in (x, z)
        centre = (foot[0] + r / s2, foot[1] + r / s2)
        b = capped_cylinder(1, centre, r, lo[1], hi[1])
    return a, b, "chamfer"


def _turned(
    n: Vector, m: Vector, along: int, span: tuple[float, float], lo_n: float, hi_n: float, lo_m: float, hi_m: float
) -> Cell:
    """The box ``lo_n <= n.x <= hi_n``, ``lo_m <= m.x <= hi_m`` and ``span`` along the axis ``along``."""
    planes = box([span[0]] * 3, [span[1]] * 3).halfspaces[2 * along : 2 * along + 2]
    return Cell(
        planes
        + (
            Halfspace(_plane(n, lo_n), 1),
            Halfspace(_plane(n, hi_n), -1),
            Halfspace(_plane(m, lo_m), 1),
            Halfspace(_plane(m, hi_m), -1),
        )
    )


def _rotated(rng: Rng, relation: str) -> tuple[Cell, Cell, str]:
    """Two boxes turned about one axis by the same angle."""
    along = int(rng.integers(3))
    u, v = [i for i in range(3) if i != along]
    p, q = _IN_PLANE[rng.integers(len(_IN_PLANE))]
    length = math.hypot(p, q)
    n, m = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    n[u], n[v] = p / length, q / length
    m[u], m[v] = -q / length, p / length
    nv, mv = (n[0], n[1], n[2]), (m[0], m[1], m[2])
    w1, w2, h1, h2 = (float(rng.integers(4, 20)) for _ in range(4))
    span = (0.0, float(rng.integers(4, 20)))
    a = _turned(nv, mv, along, span, 0.0, w1, 0.0, h1)
    shift = float(rng.integers(0, int(h1) - 1))
    if relation == "touching":
        b = _turned(nv, mv, along, span, w1, w1 + w2, shift, shift + h2)
    elif relation == "overlapping":
        b = _turned(nv, mv, along, span, w1 - 1.0, w1 + w2, shift, shift + h2)
    elif relation == "disjoint":
        b = _turned(nv, mv, along, span, w1 + 0.5, w1 + w2, shift, shift + h2)
    else:  # grazing: corner to corner, meeting along the line n.x = w1, m.x = h1
        b = _turned(nv, mv, along, span, w1, w1 + w2, h1, h1 + h2)
    return a, b, "rotated"


def _near_parallel(rng: Rng, relation: str) -> tuple[Cell, Cell, str]:
    """Half-boxes cut by planes 0.01 rad apart: a thin wedge shared, or a thin gap."""
    cell, lo, hi = _box(rng, size=(8, 25))
    n = _in_plane(rng)
    k = [i for i in range(3) if n[i] == 0.0][0]
    u, v = [i for i in range(3) if i != k]
    turn = 0.01
    rotated = [0.0, 0.0, 0.0]
    rotated[u] = n[u] * math.cos(turn) - n[v] * math.sin(turn)
    rotated[v] = n[u] * math.sin(turn) + n[v] * math.cos(turn)
    centre = [0.5 * (a + b) for a, b in zip(lo, hi)]
    first = _through(n, centre)
    diagonal = math.dist(lo, hi)
    if relation == "overlapping":  # both planes through the centre: they cross inside the box
        second = _through(_unit(rotated), centre)
    else:  # disjoint: moved off by more than the turn opens across the box
        shift = 2.0 * turn * diagonal + 0.2
        second = _through(_unit(rotated), [c + shift * x for c, x in zip(centre, n)])
    return _with(cell, Halfspace(first, -1)), _with(cell, Halfspace(second, 1)), "near_parallel"


def _rod(rng: Rng, relation: str) -> tuple[Cell, Cell, str]:
    """A capped rod with a tilted end (and a sleeve of the same end), or a tilted plane tangent to it."""
    axis = int(rng.integers(3))
    u, v = [i for i in range(3) if i != axis]
    r = float(rng.integers(2, 6))
    centre = (float(rng.integers(8, 20)), float(rng.integers(8, 20)))
    lo, hi = 0.0, float(rng.integers(10, 30))
    rod = capped_cylinder(axis, centre, r, lo, hi)
    if relation == "touching":  # a sleeve around the rod, both cut by the same tilted end
        n = [0.0, 0.0, 0.0]
        n[axis], n[u] = 2.0, 1.0
        end = _plane(_unit(n), (2.0 * hi + centre[0] - 2.0 * r) / math.sqrt(5.0))
        sleeve = capped_cylinder(axis, centre, r + float(rng.integers(1, 4)), lo, hi + 10.0, bore=r)
        return _with(rod, Halfspace(end, -1)), _with(sleeve, Halfspace(end, -1)), "rod"
    # tangent: a block beyond a tilted plane parallel to the rod's axis, tangent to its side
    p, q = _IN_PLANE[rng.integers(len(_IN_PLANE))]
    n = [0.0, 0.0, 0.0]
    n[u], n[v] = p / math.hypot(p, q), q / math.hypot(p, q)
    point = [0.0, 0.0, 0.0]
    point[u], point[v] = centre[0] + r * n[u], centre[1] + r * n[v]
    tangent = _through((n[0], n[1], n[2]), point)
    return rod, _with(box((-12, -12, -12), (40, 40, 40)), Halfspace(tangent, 1)), "rod"


_BUILDERS: dict[str, tuple[Callable[[Rng, str], tuple[Cell, Cell, str]], ...]] = {
    "touching": (lambda r, _: _wedge(r), _chamfer, _rotated, _rod),
    "overlapping": (_chamfer, _rotated, _near_parallel),
    "disjoint": (_chamfer, _rotated, _near_parallel),
    "grazing": (_chamfer, _rotated),
    "tangent": (_chamfer, _rod),
}


def generate_tilted_pairs(n: int, seed: int) -> list[LabelledPair]:
    """``n`` pairs, as many of each relation, the same for the same seed."""
    rng = np.random.default_rng(seed)
    pairs = []
    for i in range(n):
        relation = RELATIONS[i % len(RELATIONS)]
        builders = _BUILDERS[relation]
        a, b, variant = builders[int(rng.integers(len(builders)))](rng, relation)
        pairs.append(LabelledPair(a, b, relation, variant))
    return pairs
