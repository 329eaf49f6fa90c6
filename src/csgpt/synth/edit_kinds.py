"""The edits a designer names, per family: what changes, to what, and the instruction in several phrasings.

Each edit kind proposes one change to a part's parameters: a parameter path (``thickness``,
``bosses[2].d``, every boss's height ``bosses[*].h``, or a list item removed, ``bosses[2]`` with
the new value ``None``) and its new value, with the instruction written from the change in plain
words. A kind returns ``None`` where the part has nothing it can change (no slot to remove, one row
of holes to take away); :func:`csgpt.synth.edits.make_edit` re-checks the edited part with the
family's checks. Needs numpy only.

Numbers in an instruction are the old value, the new value, the difference, or the position of the
feature the instruction names (a boss ``at (25, 35)``); counts of one are written as words.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from csgpt.synth.families.base import DRILLS, THICKNESSES, Draw, Params

__all__ = ["EDIT_KINDS", "EditKind", "Proposal"]


@dataclass(frozen=True)
class Proposal:
    """One change to a part's parameters, and its instruction in several phrasings.

    Attributes:
        parameter: the parameter path (see :func:`csgpt.synth.edits.apply_change`).
        new: its new value (``None``: the list item at the path is removed).
        instructions: the instruction, phrased several ways; the first is the plainest.
    """

    parameter: str
    new: Any
    instructions: tuple[str, ...]


@dataclass(frozen=True)
class EditKind:
    """A kind of edit of one family.

    Attributes:
        name: the name the manifest records (``thickness``, ``hole_rows``, ``remove_boss``).
        propose: a change to checked parameters, drawn with a :class:`Draw`; ``None`` where this
            part has nothing this kind can change.
    """

    name: str
    propose: Callable[[Params, Draw], Proposal | None]


_DIMENSIONS = {
    "thickness": ("thicker", "thinner", "thick"),
    "height": ("taller", "lower", "high"),
    "length": ("longer", "shorter", "long"),
    "diameter": ("wider", "narrower", "in diameter"),
}
"""For each dimension: the comparative when it grows, when it shrinks, and the word after a size."""


def _mm(x: float) -> str:
    return f"{x:g} mm"


def _resized(thing: str, dimension: str, old: float, new: float) -> tuple[str, ...]:
    """``make the plate 3 mm thicker``, ``increase the thickness of the plate by 3 mm``, and so on."""
    more, less, after_size = _DIMENSIONS[dimension]
    delta, grows = abs(new - old), new > old
    return (
        f"make {thing} {_mm(delta)} {more if grows else less}",
        f"{'increase' if grows else 'reduce'} the {dimension} of {thing} by {_mm(delta)}",
        f"change the {dimension} of {thing} from {_mm(old)} to {_mm(new)}",
        f"make {thing} {_mm(new)} {after_size}",
    )


_WORDS = {1: "one", 2: "two", 3: "three", 4: "four"}


def _recounted(one: str, things: str, old: int, new: int) -> tuple[str, ...]:
    """``add one more row of holes``, ``use 3 rows of holes instead of 2``, and so on (``one`` singular)."""
    delta = abs(new - old)
    if old == 0:
        first = f"add a {one}" if delta == 1 else f"add {_WORDS.get(delta, str(delta))} {things}"
    elif delta == 1:
        first = f"add one more {one}" if new > old else f"remove one {one}"
    else:
        many = _WORDS.get(delta, str(delta))
        first = f"add {many} more {things}" if new > old else f"remove {many} {things}"
    return (
        first,
        f"leave no {things}"
        if new == 0
        else f"use a single {one}"
        if new == 1
        else f"use {new} {things} instead of {old}",
        f"change the number of {things} from {old} to {new}",
    )


def _nearby(old: float, values: Sequence[float], most: float) -> list[float]:
    """The values other than ``old`` within ``most`` of it."""
    return [v for v in values if v != old and abs(v - old) <= most]


def _pick(d: Draw, values: Sequence[Any]) -> Any:
    return d.pick(values) if values else None


def _resize(
    key: str, thing: str, dimension: str, values: Sequence[float], most: float
) -> Callable[[Params, Draw], Proposal | None]:
    """A kind that sets parameter ``key`` to another of ``values``, at most ``most`` from it."""

    def propose(p: Params, d: Draw) -> Proposal | None:
        new = _pick(d, _nearby(p[key], values, most))
        return None if new is None else Proposal(key, new, _resized(thing, dimension, p[key], new))

    return propose


def _recount(key: str, one: str, things: str, lo: int, hi: int) -> Callable[[Params, Draw], Proposal | None]:
    """A kind that sets count ``key`` one up or one down, within ``lo..hi``."""

    def propose(p: Params, d: Draw) -> Proposal | None:
        new = _pick(d, [n for n in (p[key] - 1, p[key] + 1) if lo <= n <= hi])
        return None if new is None else Proposal(key, new, _recounted(one, things, p[key], new))

    return propose


def _toggle(key: str, on: tuple[str, ...], off: tuple[str, ...]) -> Callable[[Params, Draw], Proposal | None]:
    """A kind that turns flag ``key`` over: adds the feature (``on`` phrasings) or removes it (``off``)."""

    def propose(p: Params, d: Draw) -> Proposal | None:
        return Proposal(key, not p[key], off if p[key] else on)

    return propose


def _feature(
    key: str,
    sizes: Callable[[Params], Sequence[float]],
    name: str,
    add_words: Callable[[Params, float], tuple[str, ...]],
) -> Callable[[Params, Draw], Proposal | None]:
    """A kind that removes an optional feature whose size ``key`` is non-zero, or adds one of ``sizes``."""

    def propose(p: Params, d: Draw) -> Proposal | None:
        if p[key]:
            return Proposal(key, 0, (f"remove the {name}", f"take the {name} off", f"make the part without the {name}"))
        new = _pick(d, sizes(p))
        return None if new is None else Proposal(key, new, add_words(p, new))

    return propose


def _at(b: Params, bosses: Sequence[Params]) -> str:
    """The boss named by its place, or ``the boss`` when it is the only one."""
    return "the boss" if len(bosses) == 1 else f"the boss at ({b['x']:g}, {b['y']:g})"


def _boss_height(p: Params, d: Draw) -> Proposal | None:
    old = p["bosses"][0]["h"]
    new = _pick(d, _nearby(old, range(5, 45, 5), 10))
    if new is None:
        return None
    things = "the bosses" if len(p["bosses"]) > 1 else "the boss"
    return Proposal("bosses[*].h", new, _resized(things, "height", old, new))


def _boss_diameter(p: Params, d: Draw) -> Proposal | None:
    k = int(d.rng.integers(len(p["bosses"])))
    b = p["bosses"][k]
    new = _pick(d, _nearby(b["d"], (8, 10, 12, 15, 16, 20, 25, 30, 40), 10))
    if new is None:
        return None
    return Proposal(f"bosses[{k}].d", new, _resized(_at(b, p["bosses"]), "diameter", b["d"], new))


def _remove_boss(p: Params, d: Draw) -> Proposal | None:
    if len(p["bosses"]) < 2:
        return None
    k = int(d.rng.integers(len(p["bosses"])))
    at = _at(p["bosses"][k], p["bosses"])
    return Proposal(f"bosses[{k}]", None, (f"remove {at}", f"delete {at}", f"take off {at}"))


def _blind_or_through(p: Params, d: Draw) -> Proposal | None:
    if p["through"]:
        depth = _mm(p["hole_depth"])
        words = (
            f"make the hole blind, {depth} deep",
            f"stop the hole {depth} deep",
            f"drill the hole {depth} deep only",
        )
        return Proposal("through", False, words)
    return Proposal(
        "through",
        True,
        ("drill the hole right through", "make the hole a through hole", "make the hole go all the way through"),
    )


def _studs(p: Params, d: Draw) -> Proposal | None:
    new = _pick(d, [n for n in (p["ny"] - 1, p["ny"] + 1) if max(1, p["nx"]) <= n <= 6])
    if new is None:
        return None
    size = f"{p['nx']} x {new}"
    grows = new > p["ny"]
    first = "make the brick one stud longer" if grows else "make the brick one stud shorter"
    return Proposal(
        "ny", new, (first, f"make it a {size} brick", f"{'add' if grows else 'remove'} a row of studs ({size} studs)")
    )


def _brick_height(p: Params, d: Draw) -> Proposal | None:
    pitch = p["pitch"]
    new = _pick(d, [h for h in (pitch // 2, pitch, pitch + pitch // 4) if h != p["height"]])
    return Proposal("height", new, _resized("the brick", "height", p["height"], new))


def _hollow(p: Params, d: Draw) -> Proposal | None:
    wall = _mm(p["wall"])
    on = (
        f"hollow out the brick with {wall} walls",
        f"make the brick hollow, walls {wall} thick",
        f"shell the brick from below, leaving {wall} walls",
    )
    off = ("make the brick solid", "fill in the hollow of the brick", "remove the hollow underneath")
    return _toggle("hollow", on, off)(p, d)


def _slot(p: Params, d: Draw) -> Proposal | None:
    depth = _mm(p["slot_depth"])
    on = (
        f"cut a slot {depth} deep between the rows of holes",
        f"add a slot {depth} deep along the plate",
        f"mill a slot between the two rows of holes, {depth} deep",
    )
    off = ("remove the slot", "fill in the slot", "make the plate without the slot")
    return _toggle("slot", on, off)(p, d)


def _spigot_words(p: Params, new: float) -> tuple[str, ...]:
    h = _mm(p["spigot_h"])
    return (
        f"add a spigot {_mm(new)} in diameter and {h} high under the flange",
        f"put a {_mm(new)} spigot, {h} high, under the disc",
        f"add a locating spigot of {_mm(new)}, {h} high",
    )


def _pillow_boss_words(p: Params, new: float) -> tuple[str, ...]:
    h = _mm(p["boss_h"])
    return (
        f"add a boss {_mm(new)} in diameter and {h} high on top of the housing",
        f"put a {_mm(new)} boss, {h} high, on the housing",
        f"add a boss of {_mm(new)}, {h} high, on top",
    )


_PLATE_DRILLS = DRILLS[:7]

EDIT_KINDS: dict[str, tuple[EditKind, ...]] = {
    "plate": (
        EditKind("thickness", _resize("thickness", "the plate", "thickness", [t for t in THICKNESSES if t >= 5], 5)),
        EditKind("hole_diameter", _resize("hole_d", "the holes", "diameter", _PLATE_DRILLS, 4)),
        EditKind("hole_rows", _recount("rows", "row of holes", "rows of holes", 1, 4)),
        EditKind("hole_columns", _recount("cols", "column of holes", "columns of holes", 1, 5)),
        EditKind("slot", _slot),
    ),
    "boss_plate": (
        EditKind("thickness", _resize("thickness", "the plate", "thickness", THICKNESSES[2:], 5)),
        EditKind("boss_height", _boss_height),
        EditKind("boss_diameter", _boss_diameter),
        EditKind("remove_boss", _remove_boss),
    ),
    "flange": (
        EditKind("thickness", _resize("thickness", "the flange", "thickness", THICKNESSES[2:8], 5)),
        EditKind("bolt_count", _recount("bolts", "bolt hole", "bolt holes", 3, 8)),
        EditKind("bolt_diameter", _resize("bolt_d", "the bolt holes", "diameter", DRILLS[:6], 4)),
        EditKind("spigot", _feature("spigot_d", lambda p: (p["hub_d"] + 10, p["hub_d"] + 20), "spigot", _spigot_words)),
    ),
    "standoff": (
        EditKind("body_length", _resize("body_h", "the body", "length", range(5, 45, 5), 10)),
        EditKind("hole_diameter", _resize("hole_d", "the hole", "diameter", (2, 3, 4, 5), 2)),
        EditKind("through_hole", _blind_or_through),
    ),
    "toy_brick": (
        EditKind("studs", _studs),
        EditKind("height", _brick_height),
        EditKind("hollow", _hollow),
    ),
    "l_bracket": (
        EditKind("thickness", _resize("thickness", "the base", "thickness", THICKNESSES[2:7], 5)),
        EditKind("hole_diameter", _resize("hole_d", "the holes", "diameter", DRILLS[:6], 4)),
        EditKind("base_holes", _recount("base_holes", "hole in the base", "holes in the base", 0, 3)),
        EditKind("upright_holes", _recount("upright_holes", "hole in the upright", "holes in the upright", 0, 3)),
    ),
    "pillow_block": (
        EditKind("bore_diameter", _resize("bore_d", "the bore", "diameter", (10, 12, 15, 16, 20, 25, 30, 35, 40), 10)),
        EditKind("bolt_diameter", _resize("bolt_d", "the bolt holes", "diameter", DRILLS[1:7], 4)),
        EditKind("boss", _feature("boss_d", lambda p: (8, 10, 12, 15), "boss", _pillow_boss_words)),
    ),
}
"""The edit kinds of each family that has them, by family name."""
