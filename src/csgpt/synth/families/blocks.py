"""Blocks: slotted, stepped, and the pillow block."""

from __future__ import annotations

import math

import numpy as np

from csgpt.synth.families.base import (
    DRILLS,
    MIN_WALL,
    OVERSHOOT,
    THICKNESSES,
    Checks,
    Draw,
    Params,
    Primitive,
    Recipe,
    add,
    box,
    cut,
    spread,
    ycyl,
    zcyl,
)

__all__ = [
    "pillow_block_draw",
    "pillow_block_problems",
    "pillow_block_recipe",
    "slotted_block_draw",
    "slotted_block_problems",
    "slotted_block_recipe",
    "stepped_block_draw",
    "stepped_block_problems",
    "stepped_block_recipe",
]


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
    return [(y - p["slot_w"] / 2, y + p["slot_w"] / 2) for y in spread(p["slots"], p["width"])]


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
    ys = spread(p["bolts_per_side"], p["width"])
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
