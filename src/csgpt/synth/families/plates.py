"""Plates: plain with counterbored holes, with bosses, with a grid of features, and the toy brick."""

from __future__ import annotations

import math

from csgpt.synth.families.base import (
    COUNTERBORES,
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
    check_grid,
    cut,
    grid,
    zcyl,
)

__all__ = [
    "boss_plate_draw",
    "boss_plate_problems",
    "boss_plate_recipe",
    "feature_plate_draw",
    "feature_plate_problems",
    "feature_plate_recipe",
    "plate_draw",
    "plate_problems",
    "plate_recipe",
    "toy_brick_draw",
    "toy_brick_problems",
    "toy_brick_recipe",
]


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
    check_grid(c, "holes", p, p["cbore_d"], 0, 0, p["length"], p["width"])
    if p["slot"]:
        c.need(MIN_WALL <= p["slot_depth"] <= p["thickness"] - MIN_WALL, "the slot must leave a floor")
        c.need(p["rows"] == 2 and p["pitch_y"] >= p["cbore_d"] + 6, "a slot needs room between two rows of holes")
    return c.problems


def plate_recipe(p: Params) -> Recipe:
    length, width, t = p["length"], p["width"], p["thickness"]
    steps = [add(box(0, 0, 0, length, width, t))]
    holes = grid(p, length / 2, width / 2)
    steps.append(cut(*(zcyl(x, y, p["hole_d"], -OVERSHOOT, t + OVERSHOOT) for x, y in holes)))
    steps.append(cut(*(zcyl(x, y, p["cbore_d"], t - p["cbore_depth"], t + OVERSHOOT) for x, y in holes)))
    if p["slot"]:  # along the plate, between the two rows of holes, 2 mm clear of the counterbores
        y0, y1 = holes[0][1] + p["cbore_d"] / 2 + 2, holes[-1][1] - p["cbore_d"] / 2 - 2
        steps.append(cut(box(-OVERSHOOT, y0, t - p["slot_depth"], length + OVERSHOOT, y1, t + OVERSHOOT)))
    return tuple(steps)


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
