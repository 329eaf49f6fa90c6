"""The steps a change may move a number by: read off the instruction's own numbers.

A designer's instruction says how much: "2 mm thicker" (2), "2 mm narrower" (a radius moves 1),
"from 10 mm to 12 mm" (2), "12 mm thick" (12 less the old number), "move the hole to (x=20.5, y=73.0)"
(20.5 less the old number). So a number of a changed surface, ``old``, moves by a size the instruction
writes, by half of one, by the difference of two (or half of it), or to one (or half of one, or a
coordinate of a place it names) that is near: a move from ``old`` smaller than the number it moves to
(12 from 10, not 2 from 35). A place's coordinates are no sizes. Where the instruction holds no
number, the steps are free.

The search's change grammar allows only these steps (:mod:`csgpt.edit.edit`): the model still chooses
which number moves, which way and by which of them, but not a size no one asked for.
"""

from __future__ import annotations

import re
from itertools import combinations

from csgpt.edit.places import named_places, without_places
from csgpt.script.writer import format_number

__all__ = ["NO_NUMBERS", "Numbers", "instruction_numbers", "steps_for"]

_NUMBER = re.compile(r"\d+(?:\.\d+)?", re.ASCII)

Numbers = tuple[tuple[float, ...], tuple[tuple[int, float], ...]]
"""An instruction's sizes, and its places' coordinates (axis, value)."""
NO_NUMBERS: Numbers = ((), ())


def instruction_numbers(instruction: str) -> Numbers:
    """The sizes the instruction writes (its numbers but those of places, signs left out: a step's sign is the
    model's to choose), and the coordinates of the places it names (:mod:`csgpt.edit.places`)."""
    sizes = tuple(float(m) for m in _NUMBER.findall(without_places(instruction)))
    return sizes, tuple(at for place in named_places(instruction) for at in place.at)


def steps_for(numbers: Numbers, old: float, axis: int | None = None) -> tuple[str, ...]:
    """The steps a number ``old`` may move by (a position on ``axis``, or another number: None), made of the
    instruction's ``numbers`` (its sizes, and its places' coordinates on that axis), written as the answer
    writes them, smallest first (none is zero)."""
    sizes_said, coordinates = numbers
    sizes = [size for n in sizes_said for size in (n, n / 2)]
    sizes += [size for a, b in combinations(sizes_said, 2) for size in (abs(a - b), abs(a - b) / 2)]
    # to a number (12 mm thick; across, its half; a place to move to): the move from ``old``, where it is near
    targets = [to for n in sizes_said for to in (n, n / 2)] + [v for on, v in coordinates if on == axis]
    sizes += [abs(to - old) for to in targets if abs(to - old) < abs(to)]
    written = {format_number(size) for size in sizes}
    return tuple(sorted((w for w in written if float(w) > 0), key=float))
