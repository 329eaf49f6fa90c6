"""Round parts along one axis: stepped shafts, flanges and standoffs."""

from __future__ import annotations

import math

import numpy as np

from csgpt.synth.families.base import (
    DIAMETERS,
    DRILLS,
    MIN_WALL,
    OVERSHOOT,
    THICKNESSES,
    Checks,
    Draw,
    Params,
    Recipe,
    add,
    cut,
    xcyl,
    zcyl,
)

__all__ = [
    "flange_draw",
    "flange_problems",
    "flange_recipe",
    "shaft_draw",
    "shaft_problems",
    "shaft_recipe",
    "standoff_draw",
    "standoff_problems",
    "standoff_recipe",
]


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
