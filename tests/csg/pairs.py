"""Pairs of cells whose relation is known by construction, for the agreement tests.

Cells are boxes (some with through holes) and capped cylinders ("rods", some with a bore) along
x, y or z, on integer millimetre coordinates, 2..60 mm in size. Each pair is built in one of
five relations, each with its verdicts:

- ``touching``: a shared face patch of positive area (no overlap, touching);
- ``overlapping``: a shared unit cube at least (overlap, touching);
- ``disjoint``: a gap between the two (neither);
- ``grazing``: contact along an edge, a circle or at a point of two faces (neither);
- ``tangent``: a cylinder's side tangent to a face or to another cylinder (neither).

Holes and bores are drilled after the relation is built, clear of a *keep* region that holds
the contact (or the shared cube), so they never change the relation.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from csgpt.csg.cells import Cell
from csgpt.csg.shapes import box, capped_cylinder, cylinder
from csgpt.csg.surfaces import AxisCylinder, other_axes

__all__ = ["RELATIONS", "LabelledPair", "generate_pairs"]

RELATIONS = ("touching", "overlapping", "disjoint", "grazing", "tangent")

Region = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
"""A closed box that holes must stay clear of."""


@dataclass(frozen=True)
class LabelledPair:
    """Two cells, the relation they were built in and the construction that built it."""

    a: Cell
    b: Cell
    relation: str
    variant: str

    @property
    def overlap(self) -> bool:
        """Whether the cells share positive volume."""
        return self.relation == "overlapping"

    @property
    def touching(self) -> bool:
        """Whether the cells overlap or share a patch of positive area."""
        return self.relation in ("touching", "overlapping")


@dataclass(frozen=True)
class _Box:
    lo: tuple[int, int, int]
    hi: tuple[int, int, int]
    holes: tuple[AxisCylinder, ...] = ()

    def cell(self) -> Cell:
        return box(self.lo, self.hi, holes=self.holes)


@dataclass(frozen=True)
class _Rod:
    axis: int
    centre: tuple[int, int]
    r: int
    lo: int
    hi: int
    bore: int | None = None

    def cell(self) -> Cell:
        return capped_cylinder(self.axis, self.centre, self.r, self.lo, self.hi, bore=self.bore)

    def coordinate(self, axis: int) -> int:
        """The centre's coordinate on one of the two axes the rod is not along."""
        return self.centre[other_axes(self.axis).index(axis)]


Solid = _Box | _Rod
Rng = np.random.Generator


def _int(rng: Rng, lo: int, hi: int) -> int:
    """A random integer in ``[lo, hi]``, both included."""
    return int(rng.integers(lo, hi + 1))


def _sign(rng: Rng) -> int:
    return 1 if rng.random() < 0.5 else -1


def _bbox(s: Solid) -> Region:
    if isinstance(s, _Box):
        return tuple(zip(s.lo, s.hi))
    out = [(0.0, 0.0)] * 3
    out[s.axis] = (s.lo, s.hi)
    for axis, c in zip(other_axes(s.axis), s.centre):
        out[axis] = (c - s.r, c + s.r)
    return tuple(out)


def _clear(cu: float, cv: float, r: float, u: tuple[float, float], v: tuple[float, float]) -> bool:
    """Whether the closed disc stays strictly apart from the closed rectangle ``u x v``."""
    du = max(u[0] - cu, 0.0, cu - u[1])
    dv = max(v[0] - cv, 0.0, cv - v[1])
    return du * du + dv * dv > r * r


def _generic(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> bool:
    """Whether two holes (axis, centre u, centre v, r) cross or miss without a tangency."""
    if a[0] == b[0]:
        d2 = (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2
        return d2 not in ((a[3] + b[3]) ** 2, (a[3] - b[3]) ** 2)
    shared = ({0, 1, 2} - {a[0], b[0]}).pop()
    ca = a[1 + other_axes(a[0]).index(shared)]
    cb = b[1 + other_axes(b[0]).index(shared)]
    return abs(ca - cb) not in (a[3] + b[3], abs(a[3] - b[3]))


def _drill(rng: Rng, s: _Box, keep: Sequence[Region], tries: int = 2) -> _Box:
    """The box with up to ``tries`` through holes, each 1 mm inside its faces and clear of ``keep``."""
    drilled: list[tuple[int, int, int, int]] = []
    for _ in range(tries):
        axis = _int(rng, 0, 2)
        u, v = other_axes(axis)
        largest = min((s.hi[u] - s.lo[u] - 2) // 2, (s.hi[v] - s.lo[v] - 2) // 2, 8)
        if largest < 1:
            continue
        r = _int(rng, 1, largest)
        cu = _int(rng, s.lo[u] + r + 1, s.hi[u] - r - 1)
        cv = _int(rng, s.lo[v] + r + 1, s.hi[v] - r - 1)
        hole = (axis, cu, cv, r)
        if all(_clear(cu, cv, r, k[u], k[v]) for k in keep) and all(_generic(hole, h) for h in drilled):
            drilled.append(hole)
    return replace(s, holes=tuple(cylinder(axis, (cu, cv), r) for axis, cu, cv, r in drilled))


def _bored(rng: Rng, s: _Rod, keep: Sequence[Region], chance: float = 0.3) -> _Rod:
    """The rod, sometimes with a coaxial bore clear of ``keep``."""
    if s.r < 2 or rng.random() >= chance:
        return s
    b = _int(rng, 1, s.r - 1)
    u, v = other_axes(s.axis)
    return replace(s, bore=b) if all(_clear(*s.centre, b, k[u], k[v]) for k in keep) else s


def _finish(rng: Rng, s: Solid, keep: Sequence[Region] = ()) -> Cell:
    return (_drill(rng, s, keep) if isinstance(s, _Box) else _bored(rng, s, keep)).cell()


def _span(rng: Rng, lo: float, hi: float, longest: int = 60) -> tuple[int, int]:
    """An integer interval of length 2..``longest`` that contains ``[lo, hi]``."""
    a = math.floor(lo) - _int(rng, 0, 12)
    b = max(math.ceil(hi) + _int(rng, 0, 12), a + 2)
    return a, min(b, a + longest)


def _random_box(rng: Rng) -> _Box:
    lo = tuple(_int(rng, -30, 30) for _ in range(3))
    hi = tuple(c + _int(rng, 2, 60) for c in lo)
    return _Box(lo, hi)


def _random_rod(rng: Rng, axis: int | None = None, r: int | None = None) -> _Rod:
    axis = _int(rng, 0, 2) if axis is None else axis
    lo = _int(rng, -30, 30)
    return _Rod(axis, (_int(rng, -30, 30), _int(rng, -30, 30)), r or _int(rng, 1, 30), lo, lo + _int(rng, 2, 60))


def _around(rng: Rng, q: Region) -> Solid:
    """A box or a rod that contains the region ``q``."""
    if rng.random() < 0.5:
        spans = [_span(rng, *q[axis]) for axis in range(3)]
        return _Box(tuple(s[0] for s in spans), tuple(s[1] for s in spans))
    axis = _int(rng, 0, 2)
    u, v = other_axes(axis)
    cu = _int(rng, math.floor(q[u][0]) - 3, math.ceil(q[u][1]) + 3)
    cv = _int(rng, math.floor(q[v][0]) - 3, math.ceil(q[v][1]) + 3)
    far = max((cu - x) ** 2 + (cv - y) ** 2 for x in q[u] for y in q[v])
    r = min(math.ceil(math.sqrt(far)) + _int(rng, 0, 6), 30)
    return _Rod(axis, (cu, cv), r, *_span(rng, *q[axis]))


def _slab(patch: Sequence[tuple[float, float]], axis: int, face: float, side: int) -> Region:
    """The region of thickness 1 on one side (``side`` = +1 above) of a patch on the plane ``axis = face``."""
    out = list(patch)
    out.insert(axis, (face, face + 1) if side > 0 else (face - 1, face))
    return tuple(out)


def _overlapping_interval(rng: Rng, lo: int, hi: int) -> tuple[tuple[int, int], tuple[int, int]]:
    """A sub-interval of ``[lo, hi]`` of length >= 1, and an interval of length >= 2 containing it."""
    o0 = _int(rng, lo, hi - 1)
    o1 = _int(rng, o0 + 1, hi)
    p0 = o0 - _int(rng, 0, 10)
    return (o0, o1), (p0, max(o1 + _int(rng, 0, 10), p0 + 2))


# --- touching ---------------------------------------------------------------------------------


def _box_on_box(rng: Rng) -> tuple[Cell, Cell, str]:
    a = _random_box(rng)
    axis, side = _int(rng, 0, 2), _sign(rng)
    face = a.hi[axis] if side > 0 else a.lo[axis]
    lo, hi, patch = [0, 0, 0], [0, 0, 0], []
    for k in other_axes(axis):
        o, (lo[k], hi[k]) = _overlapping_interval(rng, a.lo[k], a.hi[k])
        patch.append(o)
    length = _int(rng, 2, 40)
    lo[axis], hi[axis] = (face, face + length) if side > 0 else (face - length, face)
    b = _Box(tuple(lo), tuple(hi))
    keep_a, keep_b = _slab(patch, axis, face, -side), _slab(patch, axis, face, side)
    return _finish(rng, a, [keep_a]), _finish(rng, b, [keep_b]), "box-face"


def _rod_on_box(rng: Rng) -> tuple[Cell, Cell, str]:
    a = _random_box(rng)
    axis, side = _int(rng, 0, 2), _sign(rng)
    face = a.hi[axis] if side > 0 else a.lo[axis]
    u, v = other_axes(axis)
    cu, cv = _int(rng, a.lo[u] + 1, a.hi[u] - 1), _int(rng, a.lo[v] + 1, a.hi[v] - 1)
    length = _int(rng, 2, 40)
    b = _Rod(axis, (cu, cv), _int(rng, 1, 20), *((face, face + length) if side > 0 else (face - length, face)))
    keep = _slab([(cu - 0.5, cu + 0.5), (cv - 0.5, cv + 0.5)], axis, face, -side)
    return _finish(rng, a, [keep]), b.cell(), "cap-on-face"


def _rod_on_rod(rng: Rng) -> tuple[Cell, Cell, str]:
    a = _random_rod(rng, r=_int(rng, 2, 25))
    r = _int(rng, 2, 25)
    length = _int(rng, 2, 40)
    if rng.random() < 0.5:  # coaxial, with bores that leave a ring of contact
        small = min(a.r, r)
        bores = [(_int(rng, 1, small - 1) if rng.random() < 0.4 else None) for _ in range(2)]
        a = replace(a, bore=bores[0])
        b = _Rod(a.axis, a.centre, r, a.hi, a.hi + length, bore=bores[1])
        return a.cell(), b.cell(), "coaxial-stack"
    while True:
        du, dv = _int(rng, -(a.r + r), a.r + r), _int(rng, -(a.r + r), a.r + r)
        if 0 < du * du + dv * dv < (a.r + r) ** 2:
            break
    b = _Rod(a.axis, (a.centre[0] + du, a.centre[1] + dv), r, a.lo - length, a.lo)
    return a.cell(), b.cell(), "offset-stack"


def _plug(rng: Rng) -> tuple[Cell, Cell, str]:
    axis = _int(rng, 0, 2)
    u, v = other_axes(axis)
    r = _int(rng, 1, 12)
    lo = [_int(rng, -30, 30) for _ in range(3)]
    hi = [c + _int(rng, 2, 50) for c in lo]
    for k in (u, v):
        hi[k] = max(hi[k], lo[k] + 2 * r + 2 + _int(rng, 0, 10))
    cu, cv = _int(rng, lo[u] + r + 1, hi[u] - r - 1), _int(rng, lo[v] + r + 1, hi[v] - r - 1)
    (o0, o1), (p0, p1) = _overlapping_interval(rng, lo[axis], hi[axis])
    plug = _Rod(axis, (cu, cv), r, p0, p1)
    keep = [(0.0, 0.0)] * 3
    keep[axis], keep[u], keep[v] = (o0, o1), (cu + r - 0.5, cu + r + 0.5), (cv - 0.5, cv + 0.5)
    drilled = _drill(rng, _Box(tuple(lo), tuple(hi)), [tuple(keep)])
    hole = (axis, cu, cv, r)
    others = [h for h in drilled.holes if _generic(hole, (h.axis, *h.center, h.r))]
    a = replace(drilled, holes=(cylinder(axis, (cu, cv), r), *others))
    return a.cell(), _bored(rng, plug, []).cell(), "plug-in-hole"


def _bore_plug(rng: Rng) -> tuple[Cell, Cell, str]:
    a = _random_rod(rng, r=_int(rng, 3, 30))
    a = replace(a, bore=_int(rng, 1, a.r - 1))
    (_, _), (p0, p1) = _overlapping_interval(rng, a.lo, a.hi)
    return a.cell(), _Rod(a.axis, a.centre, a.bore, p0, p1).cell(), "plug-in-bore"


# --- overlapping ------------------------------------------------------------------------------


def _overlapping(rng: Rng) -> tuple[Cell, Cell, str]:
    p = [_int(rng, -20, 20) for _ in range(3)]
    q: Region = ((p[0], p[0] + 1), (p[1], p[1] + 1), (p[2], p[2] + 1))
    a, b = _around(rng, q), _around(rng, q)
    variant = "-".join(f"rod{'xyz'[s.axis]}" if isinstance(s, _Rod) else "box" for s in (a, b))
    return _finish(rng, a, [q]), _finish(rng, b, [q]), variant


# --- disjoint ---------------------------------------------------------------------------------


def _random_solid(rng: Rng) -> Solid:
    return _random_box(rng) if rng.random() < 0.5 else _random_rod(rng)


def _moved(s: Solid, offset: Sequence[int]) -> Solid:
    if isinstance(s, _Box):
        return _Box(tuple(a + o for a, o in zip(s.lo, offset)), tuple(a + o for a, o in zip(s.hi, offset)))
    u, v = other_axes(s.axis)
    centre = (s.centre[0] + offset[u], s.centre[1] + offset[v])
    return replace(s, centre=centre, lo=s.lo + offset[s.axis], hi=s.hi + offset[s.axis])


def _gap(rng: Rng) -> tuple[Cell, Cell, str]:
    a, b = _random_solid(rng), _random_solid(rng)
    ba, bb = _bbox(a), _bbox(b)
    axis, side = _int(rng, 0, 2), _sign(rng)
    offset = [0, 0, 0]
    for k in range(3):
        offset[k] = round(ba[k][0] - bb[k][0]) + _int(rng, -10, 10)
    gap = _int(rng, 1, 8)
    if side > 0:
        offset[axis] = round(ba[axis][1] + gap - bb[axis][0])
    else:
        offset[axis] = round(ba[axis][0] - gap - bb[axis][1])
    return _finish(rng, a), _finish(rng, _moved(b, offset)), "gap"


def _past_corner(rng: Rng) -> tuple[Cell, Cell, str]:
    """A rod beside a box's edge, inside the box's corner square but clear of the edge."""
    a = _random_box(rng)
    axis = _int(rng, 0, 2)
    u, v = other_axes(axis)
    while True:
        du, dv = _int(rng, 1, 8), _int(rng, 1, 8)
        r = _int(rng, max(du, dv), 12)
        if r * r < du * du + dv * dv:
            break
    su, sv = _sign(rng), _sign(rng)
    cu = a.hi[u] + du if su > 0 else a.lo[u] - du
    cv = a.hi[v] + dv if sv > 0 else a.lo[v] - dv
    (_, _), (p0, p1) = _overlapping_interval(rng, a.lo[axis], a.hi[axis])
    return _finish(rng, a), _Rod(axis, (cu, cv), r, p0, p1).cell(), "past-corner"


def _loose_plug(rng: Rng) -> tuple[Cell, Cell, str]:
    a = _random_rod(rng, r=_int(rng, 3, 30))
    a = replace(a, bore=_int(rng, 2, a.r - 1))
    bore: int = a.bore
    r = _int(rng, 1, bore - 1)
    while True:
        du, dv = _int(rng, -bore, bore), _int(rng, -bore, bore)
        if (math.sqrt(du * du + dv * dv) + r) < bore:
            break
    (_, _), (p0, p1) = _overlapping_interval(rng, a.lo, a.hi)
    b = _Rod(a.axis, (a.centre[0] + du, a.centre[1] + dv), r, p0, p1)
    return a.cell(), b.cell(), "loose-in-bore"


def _parallel_apart(rng: Rng) -> tuple[Cell, Cell, str]:
    """Two parallel rods whose bounding boxes overlap but which miss each other."""
    a = _random_rod(rng, r=_int(rng, 2, 20))
    r = _int(rng, 2, 20)
    reach = a.r + r
    while True:
        du, dv = _int(rng, 1, reach - 1), _int(rng, 1, reach - 1)
        if du * du + dv * dv > reach * reach:
            break
    (_, _), (p0, p1) = _overlapping_interval(rng, a.lo, a.hi)
    b = _Rod(a.axis, (a.centre[0] + _sign(rng) * du, a.centre[1] + _sign(rng) * dv), r, p0, p1)
    return a.cell(), b.cell(), "parallel-apart"


# --- grazing ----------------------------------------------------------------------------------


def _box_edge(rng: Rng) -> tuple[Cell, Cell, str]:
    """Boxes that abut on two axes (an edge) or on all three (a corner)."""
    a = _random_box(rng)
    corner = rng.random() < 0.3
    free = -1 if corner else _int(rng, 0, 2)
    lo, hi = [0, 0, 0], [0, 0, 0]
    keep_a, keep_b = [(0.0, 0.0)] * 3, [(0.0, 0.0)] * 3
    for k in range(3):
        if k == free:
            o, (lo[k], hi[k]) = _overlapping_interval(rng, a.lo[k], a.hi[k])
            keep_a[k] = keep_b[k] = o
            continue
        size = _int(rng, 2, 40)
        if _sign(rng) > 0:
            lo[k], hi[k] = a.hi[k], a.hi[k] + size
            keep_a[k], keep_b[k] = (a.hi[k] - 1, a.hi[k]), (a.hi[k], a.hi[k] + 1)
        else:
            lo[k], hi[k] = a.lo[k] - size, a.lo[k]
            keep_a[k], keep_b[k] = (a.lo[k], a.lo[k] + 1), (a.lo[k] - 1, a.lo[k])
    b = _Box(tuple(lo), tuple(hi))
    variant = "box-corner" if corner else "box-edge"
    return _finish(rng, a, [tuple(keep_a)]), _finish(rng, b, [tuple(keep_b)]), variant


def _ring(rng: Rng) -> tuple[Cell, Cell, str]:
    """A rod stacked on a bored rod whose bore is the rod's radius: they meet on a circle."""
    b = _random_rod(rng, r=_int(rng, 3, 30))
    r = _int(rng, 1, b.r - 1)
    b = replace(b, bore=r)
    length = _int(rng, 2, 40)
    a = (
        _Rod(b.axis, b.centre, r, b.hi, b.hi + length)
        if rng.random() < 0.5
        else _Rod(b.axis, b.centre, r, b.lo - length, b.lo)
    )
    return _bored(rng, a, []).cell(), b.cell(), "ring"


def _rim(rng: Rng) -> tuple[Cell, Cell, str]:
    """A rod stacked on the plane of a box face, its end disc touching the face's edge at a point."""
    a = _random_box(rng)
    axis, side = _int(rng, 0, 2), _sign(rng)
    face = a.hi[axis] if side > 0 else a.lo[axis]
    u, v = other_axes(axis)
    r = _int(rng, 1, 15)
    beyond, within = (u, v) if rng.random() < 0.5 else (v, u)
    centre = [0, 0, 0]
    centre[beyond] = a.hi[beyond] + r if _sign(rng) > 0 else a.lo[beyond] - r
    centre[within] = _int(rng, a.lo[within] + 1, a.hi[within] - 1)
    cu, cv = centre[u], centre[v]
    length = _int(rng, 2, 40)
    b = _Rod(axis, (cu, cv), r, *((face, face + length) if side > 0 else (face - length, face)))
    return a.cell(), _bored(rng, b, []).cell(), "rim-on-edge"


def _disc_point(rng: Rng) -> tuple[Cell, Cell, str]:
    """Stacked parallel rods whose end discs touch at one point."""
    a = _random_rod(rng, r=_int(rng, 1, 25))
    r = _int(rng, 1, 25)
    du, dv = _tangent_offset(rng, a.r + r)
    length = _int(rng, 2, 40)
    b = _Rod(a.axis, (a.centre[0] + du, a.centre[1] + dv), r, a.hi, a.hi + length)
    return a.cell(), b.cell(), "disc-point"


def _tangent_offset(rng: Rng, d: int) -> tuple[int, int]:
    """An integer offset of length ``d``: along an axis, or a Pythagorean triple when ``d`` allows."""
    offsets = [(d, 0), (0, d)]
    if d % 5 == 0:
        m = d // 5
        offsets += [(3 * m, 4 * m), (4 * m, 3 * m)]
    if d % 13 == 0:
        m = d // 13
        offsets += [(5 * m, 12 * m), (12 * m, 5 * m)]
    du, dv = offsets[_int(rng, 0, len(offsets) - 1)]
    return _sign(rng) * du, _sign(rng) * dv


# --- tangent ----------------------------------------------------------------------------------


def _rod_beside_box(rng: Rng) -> tuple[Cell, Cell, str]:
    """A rod lying on a box face, parallel to it: a line of contact."""
    a = _random_box(rng)
    face_axis, side = _int(rng, 0, 2), _sign(rng)
    along, across = other_axes(face_axis)
    if rng.random() < 0.5:
        along, across = across, along
    face = a.hi[face_axis] if side > 0 else a.lo[face_axis]
    r = _int(rng, 1, 20)
    centre = [0, 0, 0]
    centre[face_axis] = face + side * r
    centre[across] = _int(rng, a.lo[across] + 1, a.hi[across] - 1)
    (o0, o1), (p0, p1) = _overlapping_interval(rng, a.lo[along], a.hi[along])
    u, v = other_axes(along)
    b = _Rod(along, (centre[u], centre[v]), r, p0, p1)
    keep = [(0.0, 0.0)] * 3
    keep[along], keep[across] = (o0, o1), (centre[across] - 1, centre[across] + 1)
    keep[face_axis] = (face - 1, face) if side > 0 else (face, face + 1)
    return _finish(rng, a, [tuple(keep)]), _bored(rng, b, []).cell(), "rod-on-face"


def _rods_side_by_side(rng: Rng) -> tuple[Cell, Cell, str]:
    a = _random_rod(rng, r=_int(rng, 1, 25))
    r = _int(rng, 1, 25)
    du, dv = _tangent_offset(rng, a.r + r)
    (_, _), (p0, p1) = _overlapping_interval(rng, a.lo, a.hi)
    b = _Rod(a.axis, (a.centre[0] + du, a.centre[1] + dv), r, p0, p1)
    return _bored(rng, a, []).cell(), _bored(rng, b, []).cell(), "rods-parallel"


def _rods_crossing(rng: Rng) -> tuple[Cell, Cell, str]:
    """Rods along different axes, one above the other: a point of contact."""
    i, j = rng.choice(3, size=2, replace=False).tolist()
    m = ({0, 1, 2} - {i, j}).pop()
    ra, rb = _int(rng, 1, 20), _int(rng, 1, 20)
    point = [_int(rng, -20, 20) for _ in range(3)]
    centre_a = list(point)
    centre_b = list(point)
    centre_b[m] = point[m] + _sign(rng) * (ra + rb)
    a_lo, a_hi = _span(rng, point[i], point[i])
    b_lo, b_hi = _span(rng, point[j], point[j])
    a = _Rod(i, tuple(centre_a[k] for k in other_axes(i)), ra, a_lo, a_hi)
    b = _Rod(j, tuple(centre_b[k] for k in other_axes(j)), rb, b_lo, b_hi)
    return a.cell(), b.cell(), "rods-crossing"


def _inside_tangent(rng: Rng) -> tuple[Cell, Cell, str]:
    """A rod in a larger hole of a box, touching the hole's side along a line."""
    axis = _int(rng, 0, 2)
    u, v = other_axes(axis)
    rh = _int(rng, 2, 14)
    rp = _int(rng, 1, rh - 1)
    lo = [_int(rng, -30, 30) for _ in range(3)]
    hi = [c + _int(rng, 2, 50) for c in lo]
    for k in (u, v):
        hi[k] = max(hi[k], lo[k] + 2 * rh + 2 + _int(rng, 0, 10))
    cu, cv = _int(rng, lo[u] + rh + 1, hi[u] - rh - 1), _int(rng, lo[v] + rh + 1, hi[v] - rh - 1)
    du, dv = _tangent_offset(rng, rh - rp)
    (_, _), (p0, p1) = _overlapping_interval(rng, lo[axis], hi[axis])
    a = _Box(tuple(lo), tuple(hi), (cylinder(axis, (cu, cv), rh),))
    return a.cell(), _Rod(axis, (cu + du, cv + dv), rp, p0, p1).cell(), "inside-hole"


def _rod_on_cap(rng: Rng) -> tuple[Cell, Cell, str]:
    """A rod lying across the end disc of another rod: a line of contact."""
    a = _random_rod(rng, r=_int(rng, 1, 25))
    side = _sign(rng)
    face = a.hi if side > 0 else a.lo
    along = [k for k in other_axes(a.axis)][_int(rng, 0, 1)]
    m = ({0, 1, 2} - {a.axis, along}).pop()
    r = _int(rng, 1, 20)
    centre = [0, 0, 0]
    centre[a.axis] = face + side * r
    centre[m] = a.coordinate(m) + _int(rng, -(a.r - 1), a.r - 1) if a.r > 1 else a.coordinate(m)
    lo, hi = _span(rng, a.coordinate(along), a.coordinate(along))
    b = _Rod(along, tuple(centre[k] for k in other_axes(along)), r, lo, hi)
    return a.cell(), b.cell(), "rod-on-cap"


_BUILDERS: dict[str, tuple[Callable[[Rng], tuple[Cell, Cell, str]], ...]] = {
    "touching": (_box_on_box, _rod_on_box, _rod_on_rod, _plug, _bore_plug),
    "overlapping": (_overlapping,),
    "disjoint": (_gap, _past_corner, _loose_plug, _parallel_apart),
    "grazing": (_box_edge, _ring, _rim, _disc_point),
    "tangent": (_rod_beside_box, _rods_side_by_side, _rods_crossing, _inside_tangent, _rod_on_cap),
}


def generate_pairs(n: int, seed: int = 0) -> list[LabelledPair]:
    """``n`` labelled pairs, the relations in turn (equally many of each when ``n`` is a multiple of 5)."""
    rng = np.random.default_rng(seed)
    pairs = []
    for i in range(n):
        relation = RELATIONS[i % len(RELATIONS)]
        builders = _BUILDERS[relation]
        a, b, variant = builders[_int(rng, 0, len(builders) - 1)](rng)
        if rng.random() < 0.5:
            a, b = b, a
        pairs.append(LabelledPair(a, b, relation, variant))
    return pairs
