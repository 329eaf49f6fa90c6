"""Families of mechanical parts: round-millimetre parameters, their checks, and the solids they make.

A family is three small functions. ``draw`` picks proportions, positions and counts from a seeded
numpy ``Generator`` as a designer would: lengths on a 5 or 10 mm grid, thicknesses and drill
sizes from preferred values, hole centres on whole millimetres. ``problems`` says why a
combination cannot be made (a hole wider than its plate, studs that do not fit, a wall under
:data:`MIN_WALL`); the empty list means it can. ``recipe`` lists the axis-aligned boxes and
axis-parallel cylinders to add and cut, in order; :mod:`csgpt.synth.generate` turns a recipe into
a solid with the CAD kernel. This module needs numpy only.

Every recipe keeps cylinders whole: a hole or boss lies inside the face it meets with a wall
left around it, so each cylindrical face is a full circle and no face is tangent to another.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from csgpt.errors import CsgptError

__all__ = [
    "FAMILIES",
    "MIN_WALL",
    "Box",
    "Checks",
    "Cylinder",
    "Draw",
    "Family",
    "ImpossiblePart",
    "Params",
    "Recipe",
    "Step",
    "add",
    "box",
    "check",
    "cut",
    "xcyl",
    "ycyl",
    "zcyl",
]

Params = dict[str, Any]
"""A part's parameters: JSON values (numbers in mm, counts, flags, lists of such dicts)."""

MIN_WALL = 1.0
"""Thinnest wall, web or clearance a part may have (mm): between holes, and from a hole to an edge."""

OVERSHOOT = MIN_WALL / 2
"""How far a through cut reaches past the faces it opens (mm): no cut face is coplanar with a face it opens,
and none reaches the next feature, which lies at least :data:`MIN_WALL` away."""

THICKNESSES = (3, 4, 5, 6, 8, 10, 12, 15, 20)
DRILLS = (3, 4, 5, 6, 8, 10, 12, 14, 16, 20)
COUNTERBORES = {3: 6, 4: 8, 5: 10, 6: 11, 8: 15, 10: 18, 12: 20, 14: 24, 16: 26, 20: 33}
"""Counterbore diameter for each drill size (mm), after the usual cap-screw tables, rounded."""
DIAMETERS = (6, 8, 10, 12, 15, 16, 20, 25, 30, 35, 40, 45, 50, 60, 70, 80)


class ImpossiblePart(CsgptError):
    """Parameters that no solid satisfies.

    Attributes:
        family: the family's name.
        params: the parameters refused.
        problems: every reason, one sentence each.
    """

    def __init__(self, family: str, params: Params, problems: Sequence[str]) -> None:
        self.family, self.params, self.problems = family, params, list(problems)
        super().__init__(f"{family}: impossible parameters: " + "; ".join(self.problems))


@dataclass(frozen=True)
class Box:
    """The box ``lo <= p <= hi`` (mm)."""

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]


@dataclass(frozen=True)
class Cylinder:
    """A solid cylinder along ``axis`` (0 x, 1 y, 2 z) from ``start`` to ``end`` on that axis.

    ``center`` gives the axis's position on the other two axes, in increasing order: (y, z) for
    x, (x, z) for y, (x, y) for z.
    """

    axis: int
    center: tuple[float, float]
    r: float
    start: float
    end: float


Primitive = Box | Cylinder


@dataclass(frozen=True)
class Step:
    """Primitives fused onto the part (``add``) or cut out of it, all at once."""

    add: bool
    shapes: tuple[Primitive, ...]


Recipe = tuple[Step, ...]


def add(*shapes: Primitive) -> Step:
    """A step that fuses the shapes onto the part."""
    return Step(True, shapes)


def cut(*shapes: Primitive) -> Step:
    """A step that cuts the shapes out of the part."""
    return Step(False, shapes)


def box(x0: float, y0: float, z0: float, x1: float, y1: float, z1: float) -> Box:
    """The box between two opposite corners."""
    return Box((x0, y0, z0), (x1, y1, z1))


def zcyl(x: float, y: float, d: float, z0: float, z1: float) -> Cylinder:
    """A cylinder along z of diameter ``d`` (designers give diameters; the kernel wants radii)."""
    return Cylinder(2, (x, y), d / 2, z0, z1)


def ycyl(x: float, z: float, d: float, y0: float, y1: float) -> Cylinder:
    """A cylinder along y of diameter ``d``."""
    return Cylinder(1, (x, z), d / 2, y0, y1)


def xcyl(y: float, z: float, d: float, x0: float, x1: float) -> Cylinder:
    """A cylinder along x of diameter ``d``."""
    return Cylinder(0, (y, z), d / 2, x0, x1)


class Draw:
    """Round-millimetre choices from a numpy ``Generator``, returned as plain Python numbers."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng

    def pick(self, values: Sequence[Any]) -> Any:
        """One of ``values``, uniformly."""
        return values[int(self.rng.integers(len(values)))]

    def mm(self, lo: float, hi: float, step: float = 1) -> int:
        """A multiple of ``step`` in ``lo..hi`` (``lo`` when the range is empty)."""
        k = int((hi - lo) // step)
        return int(lo + step * int(self.rng.integers(k + 1))) if k > 0 else int(lo)

    def count(self, lo: int, hi: int, decay: float = 0.6) -> int:
        """An integer in ``lo..hi``, each value ``decay`` times as likely as the one below it."""
        weights = decay ** np.arange(hi - lo + 1)
        return lo + int(self.rng.choice(hi - lo + 1, p=weights / weights.sum()))

    def chance(self, p: float) -> bool:
        """True with probability ``p``."""
        return bool(self.rng.random() < p)

    def subset(self, n: int, k: int) -> list[int]:
        """``k`` distinct integers of ``0..n-1``, in increasing order."""
        return sorted(int(i) for i in self.rng.choice(n, size=min(k, n), replace=False))


class Checks:
    """Collects every problem with a set of parameters, so that all are reported at once."""

    def __init__(self) -> None:
        self.problems: list[str] = []

    def need(self, ok: bool, problem: str) -> None:
        """Record ``problem`` unless ``ok``."""
        if not ok:
            self.problems.append(problem)

    def whole(self, name: str, *values: float) -> None:
        """Positions a drawing would dimension, such as hole centres, must lie on whole millimetres."""
        self.need(all(float(v).is_integer() for v in values), f"{name} must lie on whole millimetres")

    def circle_in(self, name: str, x: float, y: float, d: float, x0: float, y0: float, x1: float, y1: float) -> None:
        """A circle of diameter ``d`` at ``(x, y)`` inside a rectangle, a wall away from its edges."""
        r = d / 2 + MIN_WALL
        self.need(x0 + r <= x <= x1 - r and y0 + r <= y <= y1 - r, f"{name} (diameter {d:g}) does not fit its face")

    def apart(self, name: str, circles: Sequence[tuple[float, float, float]]) -> None:
        """Circles ``(x, y, d)`` a wall apart from one another."""
        for i, (xa, ya, da) in enumerate(circles):
            for xb, yb, db in circles[i + 1 :]:
                if math.hypot(xa - xb, ya - yb) < (da + db) / 2 + MIN_WALL:
                    self.problems.append(f"{name} overlap or leave a wall under {MIN_WALL:g} mm")
                    return

    def positive(self, params: Params, *names: str) -> None:
        """Each named parameter above zero."""
        for name in names:
            self.need(params[name] > 0, f"{name} must be positive")


def _row(n: int, pitch: float, centre: float) -> list[float]:
    """``n`` positions ``pitch`` apart, centred on ``centre``."""
    return [centre + (i - (n - 1) / 2) * pitch for i in range(n)]


def _grid(p: Params, cx: float, cy: float) -> list[tuple[float, float]]:
    return [(x, y) for y in _row(p["rows"], p["pitch_y"], cy) for x in _row(p["cols"], p["pitch_x"], cx)]


def _check_grid(c: Checks, name: str, p: Params, d: float, x0: float, y0: float, x1: float, y1: float) -> None:
    """A grid of ``rows x cols`` circles of diameter ``d`` in a rectangle, each a wall from the next."""
    c.need(p["rows"] >= 1 and p["cols"] >= 1, f"{name}: rows and cols must be at least 1")
    points = _grid(p, (x0 + x1) / 2, (y0 + y1) / 2)
    c.whole(f"{name} centres", *(v for xy in points for v in xy))
    for x, y in points:
        c.circle_in(name, x, y, d, x0, y0, x1, y1)
    c.apart(name, [(x, y, d) for x, y in points])


# --- plates, flanges and shafts -------------------------------------------------------------------


def plate_draw(d: Draw) -> Params:
    length = d.mm(40, 200, 10)
    hole = d.pick(DRILLS[:7])
    thickness = d.pick([t for t in THICKNESSES if t >= 5])
    rows, cols = d.count(1, 3), d.count(1, 4)
    cb = COUNTERBORES[hole]
    width = d.mm(30, min(length, 160), 10)
    least = cb + 2 + cb % 2  # even pitches keep a centred grid on whole millimetres
    return {
        "length": length,
        "width": width,
        "thickness": thickness,
        "rows": rows,
        "cols": cols,
        "pitch_x": d.mm(least, (length - cb - 4) / max(cols - 1, 1), 2),
        "pitch_y": d.mm(least + (12 if rows == 2 else 0), (width - cb - 4) / max(rows - 1, 1), 2),
        "hole_d": hole,
        "cbore_d": cb,
        "cbore_depth": d.mm(2, thickness - 2),
        "slot": rows == 2 and d.chance(0.5),
        "slot_depth": d.mm(1, thickness - 2),
    }


def plate_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "length", "width", "thickness", "hole_d")
    c.need(p["cbore_d"] >= p["hole_d"] + 2 * MIN_WALL, "the counterbore must be wider than the hole by two walls")
    c.need(MIN_WALL <= p["cbore_depth"] <= p["thickness"] - MIN_WALL, "the counterbore must leave a floor")
    _check_grid(c, "holes", p, p["cbore_d"], 0, 0, p["length"], p["width"])
    if p["slot"]:
        c.need(MIN_WALL <= p["slot_depth"] <= p["thickness"] - MIN_WALL, "the slot must leave a floor")
        c.need(p["rows"] == 2 and p["pitch_y"] >= p["cbore_d"] + 6, "a slot needs room between two rows of holes")
    return c.problems


def plate_recipe(p: Params) -> Recipe:
    length, width, t = p["length"], p["width"], p["thickness"]
    steps = [add(box(0, 0, 0, length, width, t))]
    holes = _grid(p, length / 2, width / 2)
    steps.append(cut(*(zcyl(x, y, p["hole_d"], -OVERSHOOT, t + OVERSHOOT) for x, y in holes)))
    steps.append(cut(*(zcyl(x, y, p["cbore_d"], t - p["cbore_depth"], t + OVERSHOOT) for x, y in holes)))
    if p["slot"]:  # along the plate, between the two rows of holes, 2 mm clear of the counterbores
        y0, y1 = holes[0][1] + p["cbore_d"] / 2 + 2, holes[-1][1] - p["cbore_d"] / 2 - 2
        steps.append(cut(box(-OVERSHOOT, y0, t - p["slot_depth"], length + OVERSHOOT, y1, t + OVERSHOOT)))
    return tuple(steps)


def shaft_draw(d: Draw) -> Params:
    n = d.count(2, 10, 0.95)
    sizes = [DIAMETERS[i] for i in d.subset(12, n)]  # distinct, smallest first
    if d.chance(0.7):  # rising to a collar and falling again, as most turned shafts do
        sizes = sizes[::2] + sizes[1::2][::-1]
    return {
        "diameters": sizes,
        "lengths": [d.mm(5, 60, 5) for _ in range(n)],
        "bore_d": d.pick((0, 0, *[b for b in (4, 5, 6, 8, 10) if b <= min(sizes) - 4])),
    }


def shaft_problems(p: Params) -> list[str]:
    c = Checks()
    ds, ls = p["diameters"], p["lengths"]
    c.need(len(ds) == len(ls) >= 2, "a stepped shaft needs as many lengths as diameters, at least two")
    c.need(all(x >= 2 for x in ds + ls), "every step must be at least 2 mm")
    c.need(all(abs(a - b) >= 2 * MIN_WALL for a, b in zip(ds, ds[1:])), "neighbouring steps need a shoulder")
    if p["bore_d"]:
        c.need(p["bore_d"] <= min(ds) - 2 * MIN_WALL, "the bore leaves a wall under the minimum in the thinnest step")
    return c.problems


def shaft_recipe(p: Params) -> Recipe:
    ends = np.cumsum([0, *p["lengths"]]).tolist()
    steps = [add(*(xcyl(0, 0, dia, a, b) for dia, a, b in zip(p["diameters"], ends, ends[1:])))]
    if p["bore_d"]:
        steps.append(cut(xcyl(0, 0, p["bore_d"], -OVERSHOOT, ends[-1] + OVERSHOOT)))
    return tuple(steps)


def flange_draw(d: Draw) -> Params:
    diameter = d.mm(50, 200, 10)
    hub = d.mm(20, diameter // 2, 5)
    bolt = d.pick(DRILLS[:6])
    return {
        "diameter": diameter,
        "thickness": d.pick(THICKNESSES[2:8]),
        "hub_d": hub,
        "hub_h": d.mm(5, 40, 5),
        "bore_d": d.mm(6, hub - 6, 2),
        "bolts": d.pick((3, 4, 4, 6, 6, 8)),
        "bolt_d": bolt,
        "pcd": d.mm(hub + bolt + 4, diameter - bolt - 4, 2),
        "spigot_d": d.pick((0, 0, hub + 10, hub + 20)),
        "spigot_h": d.mm(2, 6),
    }


def flange_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "diameter", "thickness", "hub_d", "hub_h", "bolt_d", "pcd")
    c.need(p["hub_d"] <= p["diameter"] - 2 * MIN_WALL, "the hub is wider than the disc")
    c.need(0 < p["bore_d"] <= p["hub_d"] - 2 * MIN_WALL, "the bore leaves no wall in the hub")
    c.need(p["bolts"] >= 2, "a bolt circle needs two bolts or more")
    inner = max(p["hub_d"], p["spigot_d"])
    c.need(p["pcd"] - p["bolt_d"] >= inner + 2 * MIN_WALL, "the bolt holes cut into the hub or spigot")
    c.need(p["pcd"] + p["bolt_d"] <= p["diameter"] - 2 * MIN_WALL, "the bolt holes break out of the rim")
    chord = p["pcd"] * math.sin(math.pi / max(p["bolts"], 2))
    c.need(chord >= p["bolt_d"] + MIN_WALL, "the bolt holes are too close to one another")
    if p["spigot_d"]:
        c.need(p["spigot_h"] > 0, "spigot_h must be positive")
        c.need(p["spigot_d"] >= p["bore_d"] + 2 * MIN_WALL, "the bore leaves no wall in the spigot")
    return c.problems


def flange_recipe(p: Params) -> Recipe:
    t, hub_top = p["thickness"], p["thickness"] + p["hub_h"]
    parts = [zcyl(0, 0, p["diameter"], 0, t), zcyl(0, 0, p["hub_d"], t, hub_top)]
    bottom = 0.0
    if p["spigot_d"]:
        bottom = -p["spigot_h"]
        parts.append(zcyl(0, 0, p["spigot_d"], bottom, 0))
    angles = [2 * math.pi * k / p["bolts"] for k in range(p["bolts"])]
    r = p["pcd"] / 2
    bolts = (zcyl(r * math.cos(a), r * math.sin(a), p["bolt_d"], -OVERSHOOT, t + OVERSHOOT) for a in angles)
    return (add(*parts), cut(zcyl(0, 0, p["bore_d"], bottom - OVERSHOOT, hub_top + OVERSHOOT), *bolts))


def standoff_draw(d: Draw) -> Params:
    body = d.pick((6, 8, 10, 12, 15, 16, 20))
    stud = d.pick([x for x in (3, 4, 5, 6, 8, 10) if x < body - 2]) if d.chance(0.6) else 0
    collar = d.pick((0, body + 4, body + 6, body + 10)) if stud else d.pick((body + 4, body + 6, body + 10))
    return {
        "body_d": body,
        "body_h": d.mm(5, 40, 5),
        "collar_d": collar,
        "collar_h": d.mm(2, 5),
        "stud_d": stud,
        "stud_h": d.mm(4, 12, 2),
        "hole_d": d.pick([h for h in (2, 3, 4, 5) if h <= min(body, stud or body) - 2] or [2]),
        "hole_depth": d.mm(4, 12, 2),
        "through": d.chance(0.3),
    }


def _standoff_stack(p: Params) -> list[tuple[float, float, float]]:
    """The coaxial sections ``(diameter, bottom, top)``, from the bottom up."""
    stack, z = [], 0.0
    for dia, h in ((p["collar_d"], p["collar_h"]), (p["body_d"], p["body_h"]), (p["stud_d"], p["stud_h"])):
        if dia:
            stack.append((dia, z, z + h))
            z += h
    return stack


def standoff_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "body_d", "body_h", "hole_d")
    c.need(bool(p["collar_d"] or p["stud_d"]), "a standoff needs a collar or a stud")
    stack = _standoff_stack(p)
    c.need(all(top - bottom > 0 for _, bottom, top in stack), "every section needs a positive height")
    c.need(all(abs(a[0] - b[0]) >= 2 * MIN_WALL for a, b in zip(stack, stack[1:])), "sections need shoulders")
    c.need(p["hole_d"] <= min(s[0] for s in stack) - 2 * MIN_WALL, "the hole leaves no wall in the thinnest section")
    if not p["through"]:
        c.need(MIN_WALL <= p["hole_depth"] <= stack[-1][2] - MIN_WALL, "the blind hole must stop inside the part")
    return c.problems


def standoff_recipe(p: Params) -> Recipe:
    stack = _standoff_stack(p)
    top = stack[-1][2]
    bottom = -OVERSHOOT if p["through"] else top - p["hole_depth"]
    return (add(*(zcyl(0, 0, dia, a, b) for dia, a, b in stack)), cut(zcyl(0, 0, p["hole_d"], bottom, top + OVERSHOOT)))


# --- plates with things on them ---------------------------------------------------------------------


def boss_plate_draw(d: Draw) -> Params:
    n = d.count(1, 9, 0.95)
    cols = d.mm(math.ceil(math.sqrt(n)), min(n, 5))
    rows = math.ceil(n / cols) + d.mm(0, 1)
    pitch, margin = d.mm(20, 50, 10), d.mm(5, 15, 5)
    height = d.mm(5, 30, 5)  # one height for all, faced in one pass
    bosses = []
    for place in d.subset(rows * cols, n):  # n places of a rows x cols lattice
        dia = d.pick([x for x in (8, 10, 12, 15, 16, 20, 25, 30, 40) if x <= pitch - 4])
        bosses.append(
            {
                "x": margin + (place % cols) * pitch + pitch // 2,
                "y": margin + (place // cols) * pitch + pitch // 2,
                "d": dia,
                "h": height,
                "bore_d": d.pick((0, 0, *[b for b in DRILLS if b <= dia - 4])),
            }
        )
    return {
        "length": 2 * margin + cols * pitch,
        "width": 2 * margin + rows * pitch,
        "thickness": d.pick(THICKNESSES[2:]),
        "bosses": bosses,
    }


def boss_plate_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "length", "width", "thickness")
    c.need(len(p["bosses"]) >= 1, "a boss plate needs a boss")
    for b in p["bosses"]:
        c.need(b["d"] > 0 and b["h"] > 0, "every boss needs a positive diameter and height")
        c.whole("boss centres", b["x"], b["y"])
        c.circle_in("a boss", b["x"], b["y"], b["d"], 0, 0, p["length"], p["width"])
        if b["bore_d"]:
            c.need(b["bore_d"] <= b["d"] - 2 * MIN_WALL, "a bore leaves no wall in its boss")
    c.apart("bosses", [(b["x"], b["y"], b["d"]) for b in p["bosses"]])
    return c.problems


def boss_plate_recipe(p: Params) -> Recipe:
    t = p["thickness"]
    bosses = p["bosses"]
    steps = [
        add(box(0, 0, 0, p["length"], p["width"], t), *(zcyl(b["x"], b["y"], b["d"], t, t + b["h"]) for b in bosses))
    ]
    bores = [zcyl(b["x"], b["y"], b["bore_d"], -OVERSHOOT, t + b["h"] + OVERSHOOT) for b in bosses if b["bore_d"]]
    if bores:
        steps.append(cut(*bores))
    return tuple(steps)


FEATURES = ("boss", "bored_boss", "stepped_boss", "block", "counterbore")


def feature_plate_draw(d: Draw) -> Params:
    pitch = d.mm(20, 40, 4)
    cols, rows = d.count(1, 3, 0.8), d.count(1, 2, 0.7)
    features = [d.pick(FEATURES) for _ in range(rows * cols)]
    if all(f == "counterbore" for f in features):
        features[0] = "boss"
    return {
        "pitch": pitch,
        "rows": rows,
        "cols": cols,
        "margin": d.mm(5, 10, 5),
        "thickness": d.pick(THICKNESSES[3:]),
        "features": features,
        "size": d.mm(6, pitch - 6, 2),
        "height": d.mm(5, 25, 5),
    }


def feature_plate_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "pitch", "margin", "thickness", "size", "height")
    c.need(p["rows"] >= 1 and p["cols"] >= 1, "rows and cols must be at least 1")
    c.need(len(p["features"]) == p["rows"] * p["cols"], "one feature per grid place")
    c.need(all(f in FEATURES for f in p["features"]), f"features are among {', '.join(FEATURES)}")
    c.need(p["size"] + 2 * MIN_WALL <= p["pitch"], "the features do not fit their grid places")
    c.need(p["size"] >= 6, "features must be at least 6 mm so that bores and steps fit")
    c.need(p["thickness"] >= 4, "a counterbore needs a plate of 4 mm or more")
    c.whole("feature centres", p["margin"] + p["pitch"] / 2)
    return c.problems


def feature_plate_recipe(p: Params) -> Recipe:
    pitch, m, t, s, h = p["pitch"], p["margin"], p["thickness"], p["size"], p["height"]
    adds: list[Primitive] = [box(0, 0, 0, 2 * m + p["cols"] * pitch, 2 * m + p["rows"] * pitch, t)]
    cuts: list[Primitive] = []
    for k, feature in enumerate(p["features"]):
        x, y = m + (k % p["cols"] + 0.5) * pitch, m + (k // p["cols"] + 0.5) * pitch
        if feature in ("boss", "bored_boss"):
            adds.append(zcyl(x, y, s, t, t + h))
        if feature == "bored_boss":
            cuts.append(zcyl(x, y, s / 2, -OVERSHOOT, t + h + OVERSHOOT))
        if feature == "stepped_boss":
            adds += [zcyl(x, y, s, t, t + h), zcyl(x, y, s / 2, t + h, t + h + 5)]
        if feature == "block":
            adds.append(box(x - s / 2, y - s / 2, t, x + s / 2, y + s / 2, t + h))
        if feature == "counterbore":
            cuts += [zcyl(x, y, s / 2, -OVERSHOOT, t + OVERSHOOT), zcyl(x, y, s, t / 2, t + OVERSHOOT)]
    return (add(*adds), cut(*cuts)) if cuts else (add(*adds),)


def toy_brick_draw(d: Draw) -> Params:
    pitch = d.pick((8, 10, 12, 16))
    nx = d.count(1, 2, 0.5)
    ny = d.count(nx, 4, 0.7)
    return {
        "pitch": pitch,
        "nx": nx,
        "ny": ny,
        "height": d.pick((pitch // 2, pitch, pitch + pitch // 4)),
        "stud_d": round(0.6 * pitch),
        "stud_h": max(2, round(0.2 * pitch)),
        "hollow": nx * ny <= 4 and d.chance(0.3),
        "wall": d.pick((1, 2)),
    }


def toy_brick_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "pitch", "nx", "ny", "height", "stud_d", "stud_h")
    c.need(p["stud_d"] + MIN_WALL <= p["pitch"], "the studs do not fit their pitch")
    c.whole("stud centres", p["pitch"] / 2)
    if p["hollow"]:
        c.need(p["wall"] >= MIN_WALL, f"walls must be at least {MIN_WALL:g} mm")
        c.need(p["height"] - p["wall"] >= MIN_WALL, "the hollow leaves no roof")
        c.need(p["pitch"] * min(p["nx"], p["ny"]) - 2 * p["wall"] >= 2, "the hollow leaves no room inside")
    return c.problems


def toy_brick_recipe(p: Params) -> Recipe:
    pitch, h = p["pitch"], p["height"]
    lx, ly = p["nx"] * pitch, p["ny"] * pitch
    studs = [
        zcyl((i + 0.5) * pitch, (j + 0.5) * pitch, p["stud_d"], h, h + p["stud_h"])
        for i in range(p["nx"])
        for j in range(p["ny"])
    ]
    steps = [add(box(0, 0, 0, lx, ly, h), *studs)]
    if p["hollow"]:
        w = p["wall"]
        steps.append(cut(box(w, w, -OVERSHOOT, lx - w, ly - w, h - w)))
    return tuple(steps)


# --- brackets, channels and blocks -----------------------------------------------------------------


def l_bracket_draw(d: Draw) -> Params:
    t = d.pick(THICKNESSES[2:7])
    return {
        "length": d.mm(30, 120, 10),
        "width": d.mm(20, 100, 10),
        "thickness": t,
        "height": d.mm(20, 100, 10),
        "upright": d.pick((t, t, t + 2, t + 5)),
        "hole_d": d.pick(DRILLS[:6]),
        "base_holes": d.count(0, 2, 0.6),
        "upright_holes": d.count(0, 2, 0.6),
        "ribs": d.count(0, 2, 0.5),
        "rib_t": d.pick((3, 4, 5, 6)),
        "rib_size": d.mm(10, 30, 5),
    }


def _l_holes(p: Params) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """Centres of the base holes (x, y) and of the upright holes (z, y): rows across the width, beyond any rib."""
    rib = p["rib_size"] if p["ribs"] else 0
    base_x = (p["upright"] + rib + p["length"]) // 2
    up_z = (p["thickness"] + rib + p["height"]) // 2
    base = [(base_x, y) for y in _spread(p["base_holes"], p["width"])]
    upright = [(up_z, y) for y in _spread(p["upright_holes"], p["width"])]
    return base, upright


def _spread(n: int, width: float) -> list[float]:
    """``n`` positions spread evenly across ``width``, on whole millimetres when ``width`` is even."""
    return _row(n, 2 * (width // (2 * (n + 1))), width / 2)


def _rib_spans(p: Params) -> list[tuple[float, float]]:
    """The y ranges of the ribs: one in the middle, or one at each end of the width."""
    w, rt = p["width"], p["rib_t"]
    if p["ribs"] == 1:
        return [(w // 2 - rt // 2, w // 2 - rt // 2 + rt)]
    return [(0, rt), (w - rt, w)][: p["ribs"]]


def l_bracket_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "length", "width", "thickness", "height", "upright", "hole_d")
    length, w, t, u, h = p["length"], p["width"], p["thickness"], p["upright"], p["height"]
    rib = p["rib_size"] if p["ribs"] else 0
    c.need(length - u >= 2 * MIN_WALL, "the base does not reach past the upright")
    c.need(h - t >= 2 * MIN_WALL, "the upright does not rise above the base")
    if p["ribs"]:
        c.need(u + rib <= length - MIN_WALL and t + rib <= h - MIN_WALL, "the ribs overhang the bracket")
        c.need(p["ribs"] * p["rib_t"] <= w - 2 * MIN_WALL, "the ribs are wider than the bracket")
    base, upright = _l_holes(p)
    c.whole("hole centres", *(v for xy in base + upright for v in xy))
    for x, y in base:
        c.circle_in("a base hole", x, y, p["hole_d"], u + rib, 0, length, w)
    for z, y in upright:
        c.circle_in("an upright hole", z, y, p["hole_d"], t + rib, 0, h, w)
    c.apart("base holes", [(x, y, p["hole_d"]) for x, y in base])
    c.apart("upright holes", [(z, y, p["hole_d"]) for z, y in upright])
    return c.problems


def l_bracket_recipe(p: Params) -> Recipe:
    length, w, t, u, h = p["length"], p["width"], p["thickness"], p["upright"], p["height"]
    adds: list[Primitive] = [box(0, 0, 0, length, w, t), box(0, 0, t, u, w, h)]
    if p["ribs"]:
        s = p["rib_size"]
        adds += [box(u, y0, t, u + s, y1, t + s) for y0, y1 in _rib_spans(p)]
    base, upright = _l_holes(p)
    cuts = [zcyl(x, y, p["hole_d"], -OVERSHOOT, t + OVERSHOOT) for x, y in base]
    cuts += [xcyl(y, z, p["hole_d"], -OVERSHOOT, u + OVERSHOOT) for z, y in upright]
    return (add(*adds), cut(*cuts)) if cuts else (add(*adds),)


def t_bracket_draw(d: Draw) -> Params:
    web = d.pick((4, 6, 8, 10, 12))
    return {
        "length": d.mm(40, 140, 10),
        "width": d.mm(20, 100, 10),
        "thickness": d.pick(THICKNESSES[2:7]),
        "web": web,
        "height": d.mm(15, 80, 5),
        "flange": d.pick((0, 0, web + 10, web + 20, web + 30)),
        "flange_t": d.pick(THICKNESSES[1:6]),
        "hole_d": d.pick(DRILLS[:6]),
        "holes": d.count(0, 2, 0.6),
    }


def _t_holes(p: Params) -> list[tuple[float, float]]:
    """Rows of holes across the width, one row in each half of the base, beside the web."""
    xs = round((p["length"] - p["web"]) / 4)
    return [(x, y) for x in (xs, p["length"] - xs) for y in _spread(p["holes"], p["width"])]


def t_bracket_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "length", "width", "thickness", "web", "height", "hole_d")
    c.need(p["web"] <= p["length"] - 4 * MIN_WALL, "the web is wider than the base")
    c.need(p["height"] >= 2 * MIN_WALL, "the web does not rise above the base")
    if p["flange"]:
        c.need(p["flange"] >= p["web"] + 2 * MIN_WALL, "the top flange is no wider than the web")
        c.need(p["flange_t"] >= MIN_WALL, "the top flange is too thin")
    holes = _t_holes(p)
    c.whole("hole centres", *(v for xy in holes for v in xy))
    for x, y in holes[: len(holes) // 2]:
        c.circle_in("a base hole", x, y, p["hole_d"], 0, 0, (p["length"] - p["web"]) / 2, p["width"])
    c.apart("base holes", [(x, y, p["hole_d"]) for x, y in holes])
    if p["flange"] and holes:
        c.need(p["flange"] <= p["length"] - p["web"] - 2 * p["hole_d"], "the top flange hides the base holes")
    return c.problems


def t_bracket_recipe(p: Params) -> Recipe:
    length, w, t, web, h = p["length"], p["width"], p["thickness"], p["web"], p["height"]
    x0, x1 = (length - web) / 2, (length + web) / 2
    adds: list[Primitive] = [box(0, 0, 0, length, w, t), box(x0, 0, t, x1, w, t + h)]
    if p["flange"]:
        f0, f1 = (length - p["flange"]) / 2, (length + p["flange"]) / 2
        adds.append(box(f0, 0, t + h, f1, w, t + h + p["flange_t"]))
    cuts = [zcyl(x, y, p["hole_d"], -OVERSHOOT, t + OVERSHOOT) for x, y in _t_holes(p)]
    return (add(*adds), cut(*cuts)) if cuts else (add(*adds),)


def u_channel_draw(d: Draw) -> Params:
    wall = d.pick(THICKNESSES[:6])
    return {
        "length": d.mm(30, 160, 10),
        "width": d.mm(20, 100, 10),
        "height": d.mm(15, 80, 5),
        "base": d.pick(THICKNESSES[:6]),
        "wall": wall,
        "ends": d.chance(0.3),
        "lip": d.pick((0, 0, 4, 5, 6, 8, 10)),
        "lip_t": d.pick(THICKNESSES[:4]),
        "hole_d": d.pick(DRILLS[:6]),
        "base_holes": d.count(0, 3, 0.6),
        "wall_holes": d.count(0, 2, 0.5),
    }


def _u_inside(p: Params) -> tuple[float, float]:
    """The x range inside the channel: between the end walls when it has them."""
    return (p["wall"], p["length"] - p["wall"]) if p["ends"] else (0, p["length"])


def _u_holes(p: Params) -> tuple[list[float], list[float]]:
    """x positions of the base holes (on the centre line) and of the side-wall holes."""
    x0, x1 = _u_inside(p)
    return _spread(p["base_holes"], x1 - x0), _spread(p["wall_holes"], x1 - x0)


def _u_wall_z(p: Params) -> float:
    """Height of the side-wall holes: half-way up the wall below the lips, on a whole millimetre."""
    top = p["height"] - (p["lip_t"] if p["lip"] else 0)
    return float(p["base"] + (top - p["base"]) // 2)


def u_channel_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "length", "width", "height", "base", "wall", "hole_d")
    w, t, b, h = p["width"], p["wall"], p["base"], p["height"]
    lip = p["lip"]
    c.need(w - 2 * t - 2 * lip >= 2 * MIN_WALL, "the walls and lips leave no channel between them")
    c.need(h - b >= 2 * MIN_WALL, "the walls do not rise above the base")
    if lip:
        c.need(p["lip_t"] > 0 and h - p["lip_t"] - b >= 2 * MIN_WALL, "the lips fill the walls' height")
    if p["ends"]:
        c.need(p["length"] - 2 * t >= 2 * MIN_WALL, "the end walls leave no room between them")
    x0, x1 = _u_inside(p)
    base, side = _u_holes(p)
    c.whole("hole centres", *(x0 + x for x in base + side), w / 2, _u_wall_z(p))
    for x in base:
        c.circle_in("a base hole", x0 + x, w / 2, p["hole_d"], x0, t, x1, w - t)
    for x in side:
        c.circle_in("a wall hole", x0 + x, _u_wall_z(p), p["hole_d"], x0, b, x1, h - (p["lip_t"] if lip else 0))
    c.apart("base holes", [(x, 0, p["hole_d"]) for x in base])
    c.apart("wall holes", [(x, 0, p["hole_d"]) for x in side])
    return c.problems


def u_channel_recipe(p: Params) -> Recipe:
    length, w, h, b, t = p["length"], p["width"], p["height"], p["base"], p["wall"]
    adds: list[Primitive] = [box(0, 0, 0, length, w, b), box(0, 0, b, length, t, h), box(0, w - t, b, length, w, h)]
    if p["ends"]:
        adds += [box(0, t, b, t, w - t, h), box(length - t, t, b, length, w - t, h)]
    if p["lip"]:  # a C section: lips along the top of the walls, turned inwards
        z0, lip = h - p["lip_t"], p["lip"]
        adds += [box(0, t, z0, length, t + lip, h), box(0, w - t - lip, z0, length, w - t, h)]
    x0, _ = _u_inside(p)
    base, side = _u_holes(p)
    cuts = [zcyl(x0 + x, w / 2, p["hole_d"], -OVERSHOOT, b + OVERSHOOT) for x in base]
    cuts += [ycyl(x0 + x, _u_wall_z(p), p["hole_d"], -OVERSHOOT, w + OVERSHOOT) for x in side]
    return (add(*adds), cut(*cuts)) if cuts else (add(*adds),)


def clevis_draw(d: Draw) -> Params:
    width = d.mm(20, 80, 10)
    length = d.mm(40, 120, 10)
    lug, lug_width = d.pick((5, 6, 8, 10, 12)), d.mm(10, width, 10)
    lug_h = d.mm(15, 60, 5)
    pin = d.pick([x for x in DRILLS[2:] if x <= min(lug_width, lug_h) - 6] or [5])
    pin_z = lug_h - pin // 2 - d.mm(3, 6)
    return {
        "length": length,
        "width": width,
        "base": d.pick(THICKNESSES[2:7]),
        "lug": lug,
        "lug_width": lug_width,
        "gap": d.mm(10, length - 2 * lug - 10, 10),
        "lug_h": lug_h,
        "pin_d": pin,
        "pin_z": pin_z,
        "web_h": d.pick((0, 0, d.mm(2, pin_z - pin // 2 - 2))),
        "corner_holes": d.pick((0, 0, 2, 4)),
        "hole_d": d.pick(DRILLS[:5]),
    }


def _clevis_lugs(p: Params) -> list[tuple[float, float]]:
    """The x ranges of the two lugs, either side of the gap at the middle."""
    mid, half = p["length"] / 2, p["gap"] / 2
    return [(mid - half - p["lug"], mid - half), (mid + half, mid + half + p["lug"])]


def _clevis_corners(p: Params) -> list[tuple[float, float]]:
    inset = p["hole_d"] // 2 + 4
    xs, ys = (inset, p["length"] - inset), (inset, p["width"] - inset)
    corners = [(x, y) for x in xs for y in ys]
    return corners[:: 4 // p["corner_holes"]] if p["corner_holes"] else []


def clevis_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "length", "width", "base", "lug", "lug_width", "gap", "lug_h", "pin_d", "hole_d")
    w, pin_z = p["width"], p["pin_z"]
    c.need(p["lug_width"] <= w, "the lugs are wider than the base")
    c.need(p["corner_holes"] in (0, 2, 4), "corner_holes is 0, 2 or 4")
    lugs = _clevis_lugs(p)
    c.need(lugs[0][0] >= 0 and lugs[1][1] <= p["length"], "the lugs overhang the base")
    c.circle_in("the pin hole", pin_z, w / 2, p["pin_d"], 0, 0, p["lug_h"], w)
    c.need(p["pin_d"] + 2 * MIN_WALL <= p["lug_width"], "the pin hole is wider than the lugs")
    c.whole("pin centre", pin_z, w / 2)
    y0, y1 = (w - p["lug_width"]) / 2, (w + p["lug_width"]) / 2
    if p["web_h"]:
        c.need(0 < p["web_h"] <= pin_z - p["pin_d"] / 2 - MIN_WALL, "the web between the lugs runs into the pin hole")
    blocked = [(lugs[0][0], lugs[1][1])] if p["web_h"] else lugs
    for x, y in _clevis_corners(p):
        c.circle_in("a corner hole", x, y, p["hole_d"], 0, 0, p["length"], w)
        clear = p["hole_d"] / 2 + MIN_WALL
        beside = all(x + clear <= a or x - clear >= b for a, b in blocked) or y + clear <= y0 or y - clear >= y1
        c.need(beside, "a corner hole runs into a lug")
    return c.problems


def clevis_recipe(p: Params) -> Recipe:
    length, w, b = p["length"], p["width"], p["base"]
    y0, y1 = (w - p["lug_width"]) / 2, (w + p["lug_width"]) / 2
    lugs = _clevis_lugs(p)
    adds: list[Primitive] = [box(0, 0, 0, length, w, b), *(box(a, y0, b, e, y1, b + p["lug_h"]) for a, e in lugs)]
    if p["web_h"]:
        adds.append(box(lugs[0][1], y0, b, lugs[1][0], y1, b + p["web_h"]))
    cuts = [xcyl(w / 2, b + p["pin_z"], p["pin_d"], -OVERSHOOT, length + OVERSHOOT)]
    cuts += [zcyl(x, y, p["hole_d"], -OVERSHOOT, b + OVERSHOOT) for x, y in _clevis_corners(p)]
    return (add(*adds), cut(*cuts))


def slotted_block_draw(d: Draw) -> Params:
    slots = d.count(1, 3, 0.5)
    height = d.mm(10, 50, 5)
    return {
        "length": d.mm(30, 120, 10),
        "width": d.mm(20 * slots, 100, 10),
        "height": height,
        "slots": slots,
        "slot_w": d.mm(4, 20, 2),
        "slot_depth": d.mm(3, height - 2),
        "cross_w": d.pick((0, 6, 8, 10, 12)) if slots == 1 else 0,
        "cross_depth": d.mm(3, height - 2),
    }


def _slot_spans(p: Params) -> list[tuple[float, float]]:
    return [(y - p["slot_w"] / 2, y + p["slot_w"] / 2) for y in _spread(p["slots"], p["width"])]


def slotted_block_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "length", "width", "height", "slots", "slot_w", "slot_depth")
    c.need(p["slot_depth"] <= p["height"] - MIN_WALL, "the slots leave no floor")
    spans = _slot_spans(p)
    edges = [0.0, *(v for s in spans for v in s), p["width"]]
    c.need(all(b - a >= MIN_WALL for a, b in zip(edges[::2], edges[1::2])), "the slots leave walls under the minimum")
    if p["cross_w"]:
        c.need(p["cross_w"] <= p["length"] - 2 * MIN_WALL, "the cross slot is wider than the block")
        c.need(MIN_WALL <= p["cross_depth"] <= p["height"] - MIN_WALL, "the cross slot leaves no floor")
        c.need(p["cross_depth"] != p["slot_depth"], "slots that cross need different depths")
    return c.problems


def slotted_block_recipe(p: Params) -> Recipe:
    length, w, h = p["length"], p["width"], p["height"]
    cuts: list[Primitive] = [
        box(-OVERSHOOT, a, h - p["slot_depth"], length + OVERSHOOT, b, h + OVERSHOOT) for a, b in _slot_spans(p)
    ]
    if p["cross_w"]:
        x0, x1 = (length - p["cross_w"]) / 2, (length + p["cross_w"]) / 2
        cuts.append(box(x0, -OVERSHOOT, h - p["cross_depth"], x1, w + OVERSHOOT, h + OVERSHOOT))
    return (add(box(0, 0, 0, length, w, h)), cut(*cuts))


def stepped_block_draw(d: Draw) -> Params:
    n = d.count(2, 10, 0.95)
    heights = np.cumsum([d.mm(5, 20, 5)] + [d.pick((3, 4, 5, 6, 8, 10, 12, 15)) for _ in range(n - 1)]).tolist()
    return {
        "width": d.mm(20, 80, 10),
        "lengths": [d.pick((8, 10, 12, 16, 20, 24, 30, 40)) for _ in heights],
        "heights": heights,
        "symmetric": d.chance(0.25),
        "hole_d": d.pick((0, 0, *DRILLS[:5])),
    }


def _treads(p: Params) -> list[tuple[float, float, float]]:
    """Each step as ``(x0, x1, height)``: up the stairs, and down again when symmetric."""
    lengths, heights = list(p["lengths"]), list(p["heights"])
    if p["symmetric"]:
        lengths += lengths[-2::-1]
        heights += heights[-2::-1]
    ends = np.cumsum([0, *lengths]).tolist()
    return list(zip(ends, ends[1:], heights))


def stepped_block_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "width")
    hs = p["heights"]
    c.need(len(hs) == len(p["lengths"]) >= 2, "a stepped block needs as many lengths as heights, at least two")
    c.need(all(x > 0 for x in p["lengths"] + hs), "every step needs a positive length and height")
    c.need(all(b - a >= MIN_WALL for a, b in zip(hs, hs[1:])), "each step must rise above the one before")
    if p["hole_d"]:
        for x0, x1, _ in _treads(p):
            c.circle_in("a step's hole", (x0 + x1) / 2, p["width"] / 2, p["hole_d"], x0, 0, x1, p["width"])
            c.whole("hole centres", (x0 + x1) / 2, p["width"] / 2)
    return c.problems


def stepped_block_recipe(p: Params) -> Recipe:
    w, treads = p["width"], _treads(p)
    steps = [add(*(box(x0, 0, 0, x1, w, h) for x0, x1, h in treads))]
    if p["hole_d"]:
        steps.append(cut(*(zcyl((x0 + x1) / 2, w / 2, p["hole_d"], -OVERSHOOT, h + OVERSHOOT) for x0, x1, h in treads)))
    return tuple(steps)


def pillow_block_draw(d: Draw) -> Params:
    bore = d.pick((10, 12, 15, 16, 20, 25, 30, 35, 40))
    housing = d.mm(10 * math.ceil((bore + 10) / 10), bore + 40, 10)
    plinth = d.pick((0, 0, 5, 10))
    return {
        "length": d.mm(housing + 2 * plinth + 30, housing + 2 * plinth + 80, 10),
        "width": d.mm(20, 60, 10),
        "base": d.pick(THICKNESSES[2:7]),
        "plinth": plinth,
        "plinth_h": d.mm(3, 10),
        "housing": housing,
        "housing_h": 2 * d.mm((bore + 7) // 2, (bore + 30) // 2),
        "bore_d": bore,
        "bolt_d": d.pick(DRILLS[1:7]),
        "bolts_per_side": d.count(1, 2, 0.5),
        "boss_d": d.pick((0, 0, 8, 10, 12, 15)),
        "boss_h": d.mm(3, 10),
    }


def _pillow_levels(p: Params) -> tuple[float, float]:
    """Heights of the housing's bottom and top: on the base, or on the plinth when it has one."""
    bottom = p["base"] + (p["plinth_h"] if p["plinth"] else 0)
    return bottom, bottom + p["housing_h"]


def _pillow_bolts(p: Params) -> list[tuple[float, float]]:
    """Bolt holes in the middle of the base's free ends, beside the housing and plinth."""
    x = round((p["length"] - p["housing"] - 2 * p["plinth"]) / 4)
    ys = _spread(p["bolts_per_side"], p["width"])
    return [(bx, y) for bx in (x, p["length"] - x) for y in ys]


def pillow_block_problems(p: Params) -> list[str]:
    c = Checks()
    c.positive(p, "length", "width", "base", "housing", "housing_h", "bore_d", "bolt_d")
    length, w, hw = p["length"], p["width"], p["housing"]
    foot = hw + 2 * p["plinth"]
    c.need(foot <= length - 4 * MIN_WALL, "the housing is wider than the base")
    if p["plinth"]:
        c.need(p["plinth"] > 0 and p["plinth_h"] > 0, "the plinth needs a positive width and height")
    bottom, top = _pillow_levels(p)
    c.whole("bore centre", (bottom + top) / 2, length / 2)
    c.circle_in(
        "the bore", length / 2, (bottom + top) / 2, p["bore_d"], (length - hw) / 2, bottom, (length + hw) / 2, top
    )
    bolts = _pillow_bolts(p)
    c.whole("bolt centres", *(v for xy in bolts for v in xy))
    for x, y in bolts[: len(bolts) // 2]:
        c.circle_in("a bolt hole", x, y, p["bolt_d"], 0, 0, (length - foot) / 2, w)
    c.apart("bolt holes", [(x, y, p["bolt_d"]) for x, y in bolts])
    if p["boss_d"]:
        c.need(p["boss_h"] > 0, "boss_h must be positive")
        c.circle_in("the boss", length / 2, w / 2, p["boss_d"], (length - hw) / 2, 0, (length + hw) / 2, w)
    return c.problems


def pillow_block_recipe(p: Params) -> Recipe:
    length, w, b, hw = p["length"], p["width"], p["base"], p["housing"]
    bottom, top = _pillow_levels(p)
    adds: list[Primitive] = [box(0, 0, 0, length, w, b), box((length - hw) / 2, 0, bottom, (length + hw) / 2, w, top)]
    if p["plinth"]:
        e = p["plinth"]
        adds.append(box((length - hw) / 2 - e, 0, b, (length + hw) / 2 + e, w, bottom))
    if p["boss_d"]:
        adds.append(zcyl(length / 2, w / 2, p["boss_d"], top, top + p["boss_h"]))
    cuts = [ycyl(length / 2, (bottom + top) / 2, p["bore_d"], -OVERSHOOT, w + OVERSHOOT)]
    cuts += [zcyl(x, y, p["bolt_d"], -OVERSHOOT, b + OVERSHOOT) for x, y in _pillow_bolts(p)]
    return (add(*adds), cut(*cuts))


# --- the registry ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Family:
    """A kind of part: how to draw its parameters, check them and list its solids.

    Attributes:
        name: the name the manifest records.
        draw: round-millimetre parameters from a :class:`Draw`.
        problems: why parameters cannot be made; empty when they can.
        recipe: the boxes and cylinders to add and cut, in order.
        weight: how often the generator picks this family, relative to the others.
        summary: one line for a person.
    """

    name: str
    draw: Callable[[Draw], Params]
    problems: Callable[[Params], list[str]]
    recipe: Callable[[Params], Recipe]
    weight: float
    summary: str

    def sample(self, rng: np.random.Generator) -> Params:
        """Parameters drawn from ``rng`` (not yet checked: see :func:`check`)."""
        return self.draw(Draw(rng))


FAMILIES: dict[str, Family] = {
    f.name: f
    for f in (
        Family(
            "plate",
            plate_draw,
            plate_problems,
            plate_recipe,
            1.5,
            "a plate with counterbored through holes, sometimes a slot",
        ),
        Family("shaft", shaft_draw, shaft_problems, shaft_recipe, 2.0, "a stepped shaft, sometimes bored"),
        Family(
            "flange",
            flange_draw,
            flange_problems,
            flange_recipe,
            1.2,
            "a flange with a hub, a bore, a bolt circle and sometimes a spigot",
        ),
        Family(
            "standoff",
            standoff_draw,
            standoff_problems,
            standoff_recipe,
            0.8,
            "a standoff: collar, body and stud with a blind or through hole",
        ),
        Family(
            "boss_plate",
            boss_plate_draw,
            boss_plate_problems,
            boss_plate_recipe,
            1.5,
            "a plate with bosses of one height, some bored",
        ),
        Family(
            "feature_plate",
            feature_plate_draw,
            feature_plate_problems,
            feature_plate_recipe,
            1.0,
            "a plate with a grid of bosses, blocks and counterbores",
        ),
        Family(
            "toy_brick",
            toy_brick_draw,
            toy_brick_problems,
            toy_brick_recipe,
            1.0,
            "a toy brick with studs, solid or hollow",
        ),
        Family(
            "l_bracket", l_bracket_draw, l_bracket_problems, l_bracket_recipe, 1.5, "an L bracket with holes and ribs"
        ),
        Family(
            "t_bracket",
            t_bracket_draw,
            t_bracket_problems,
            t_bracket_recipe,
            0.6,
            "a T bracket or I section with holes in the base",
        ),
        Family(
            "u_channel",
            u_channel_draw,
            u_channel_problems,
            u_channel_recipe,
            0.8,
            "a U or C channel, or an open tray, with holes",
        ),
        Family(
            "clevis",
            clevis_draw,
            clevis_problems,
            clevis_recipe,
            1.0,
            "a base with two lugs, a pin hole through them and sometimes a web between",
        ),
        Family(
            "slotted_block",
            slotted_block_draw,
            slotted_block_problems,
            slotted_block_recipe,
            0.8,
            "a block with slots along it and sometimes one across",
        ),
        Family(
            "stepped_block",
            stepped_block_draw,
            stepped_block_problems,
            stepped_block_recipe,
            1.5,
            "a block of steps, one way or both, sometimes drilled",
        ),
        Family(
            "pillow_block",
            pillow_block_draw,
            pillow_block_problems,
            pillow_block_recipe,
            0.8,
            "a pillow block: base, plinth, bored housing, bolt holes, sometimes a boss",
        ),
    )
}
"""Every family by name.

The weights shape the corpus's cells per part (as GEOUNED splits the parts) towards the paper's
Figure 4: many small parts, fewer large ones, every count from 2 to 10. Most families give 2 to 5
cells; shafts, stepped blocks and boss plates spread evenly up to 10. ``bench/synth_speed.py``
measures the result.
"""


def check(family: str, params: Params) -> Recipe:
    """The recipe of a part, after checking that its parameters can be made.

    Raises:
        ImpossiblePart: the family is unknown or the parameters cannot be made; it lists every reason.
    """
    if family not in FAMILIES:
        raise ImpossiblePart(family, params, [f"no such family; the families are {', '.join(FAMILIES)}"])
    try:
        problems = FAMILIES[family].problems(params)
    except (KeyError, TypeError, ValueError, ZeroDivisionError) as e:
        problems = [f"malformed parameters ({type(e).__name__}: {e})"]
    if problems:
        raise ImpossiblePart(family, params, problems)
    return FAMILIES[family].recipe(params)
