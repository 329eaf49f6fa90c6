"""Brackets and channels: L and T brackets, U channels and clevises."""

from __future__ import annotations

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
    xcyl,
    ycyl,
    zcyl,
)

__all__ = [
    "clevis_draw",
    "clevis_problems",
    "clevis_recipe",
    "l_bracket_draw",
    "l_bracket_problems",
    "l_bracket_recipe",
    "t_bracket_draw",
    "t_bracket_problems",
    "t_bracket_recipe",
    "u_channel_draw",
    "u_channel_problems",
    "u_channel_recipe",
]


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
    base = [(base_x, y) for y in spread(p["base_holes"], p["width"])]
    upright = [(up_z, y) for y in spread(p["upright_holes"], p["width"])]
    return base, upright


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
    return [(x, y) for x in (xs, p["length"] - xs) for y in spread(p["holes"], p["width"])]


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
    return spread(p["base_holes"], x1 - x0), spread(p["wall_holes"], x1 - x0)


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
