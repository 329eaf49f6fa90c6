"""Which way an instruction says the part changes, and whether an answer goes that way.

"Make the plate 5 mm thicker" adds material and "2 mm thinner" takes it away; "make the hole 2 mm
wider" takes it away too, because a hole (a bore, a slot) is where material is not. "Move the hole
2 mm along +x" moves it towards +x. The edit model gets the surfaces and the size of a step right
more often than its sign, so the search checks the sign against the words: among the answers that
pass, those that agree with more of what the instruction says come first (:mod:`csgpt.edit.edit`,
beside the places of :mod:`csgpt.edit.places`).

* :func:`said_volume_change`: +1 where the words make the part larger (a feature thicker, taller,
  wider, longer... or a hole narrower, shallower...), -1 where smaller, 0 where they do not say
  (a removal, a move, "12 mm thick", words both ways);
* :func:`said_moves`: the signed axes a move names ("along +x", "in -z").
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import parameters
from csgpt.csg.volume import cell_volume
from csgpt.edit.places import position_axis
from csgpt.script.edits import EditAnswer
from csgpt.script.model import Script

__all__ = ["agreements", "said_moves", "said_volume_change"]

LARGER = frozenset(
    [
        "thicker",
        "taller",
        "wider",
        "longer",
        "larger",
        "bigger",
        "deeper",
        "higher",
        "increase",
        "enlarge",
        "widen",
        "thicken",
        "lengthen",
    ]
)
SMALLER = frozenset(
    [
        "thinner",
        "shorter",
        "narrower",
        "smaller",
        "shallower",
        "lower",
        "reduce",
        "decrease",
        "shrink",
        "shorten",
        "narrow",
    ]
)
VOIDS = frozenset(
    [
        "hole",
        "holes",
        "bore",
        "bores",
        "slot",
        "slots",
        "cutout",
        "cutouts",
        "pocket",
        "pockets",
        "groove",
        "grooves",
        "recess",
        "counterbore",
        "counterbores",
    ]
)
"""Features that are where material is not: making one larger makes the part smaller."""

_FROM_TO = re.compile(r"from (\d+(?:\.\d+)?) ?mm to (\d+(?:\.\d+)?) ?mm", re.ASCII)
_MOVE = re.compile(r"\b(?:along|in) ([+-])([xyz])\b", re.ASCII)
_WORD = re.compile(r"[a-z]+", re.ASCII)


def said_volume_change(instruction: str) -> int:
    """+1, -1 or 0: whether the instruction's words make the part larger, smaller, or do not say."""
    text = instruction.lower()
    words = set(_WORD.findall(text))
    way = (1 if words & LARGER else 0) - (1 if words & SMALLER else 0)
    span = _FROM_TO.search(text)
    if way == 0 and span is not None and float(span[1]) != float(span[2]):
        way = 1 if float(span[2]) > float(span[1]) else -1
    return -way if words & VOIDS else way


def said_moves(instruction: str) -> tuple[tuple[int, int], ...]:
    """The (axis, sign) of each move the instruction names: ``along +x`` is (0, +1)."""
    return tuple(("xyz".index(axis), 1 if sign == "+" else -1) for sign, axis in _MOVE.findall(instruction.lower()))


def _volume(cells: Sequence[Cell]) -> float:
    return sum(cell_volume(c) for c in cells)


def _moved_along(answer: EditAnswer, before: Script, axis: int) -> list[float]:
    """How far each changed surface's number on ``axis`` moved (a plane's position, a cylinder's axis)."""
    steps = []
    for name in answer.changed:
        old, new = parameters(before.names[name]), parameters(answer.added.names[name])
        steps += [new[key] - old[key] for key in old if position_axis(key) == axis]
    return steps


def agreements(answer: EditAnswer, before: Script, volume_change: int, moves: Sequence[tuple[int, int]]) -> int:
    """How many of the instruction's words the answer agrees with: its volume changes the way
    ``volume_change`` says (when it says), and it moves surfaces along each of ``moves``."""
    agree = 0
    if volume_change:
        change = _volume(answer.added.cells) - _volume([before.cells[i] for i in answer.removed])
        agree += change * volume_change > 0
    for axis, sign in moves:
        agree += any(step * sign > 0 for step in _moved_along(answer, before, axis))
    return agree
