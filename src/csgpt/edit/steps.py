"""The steps a change may move a number by: read off the instruction's own numbers.

A designer's instruction says how much: "2 mm thicker" (2), "2 mm narrower" (a radius moves 1),
"from 10 mm to 12 mm" (2), "12 mm thick" (12 less the old number), "move the hole to (x=20.5, y=73.0)"
(20.5 less the old number). So a number of a changed surface, ``old``, moves by a number of the
instruction, by half of one, by the difference of two (or half of it), or to one (or half of one)
that is near: a move from ``old`` smaller than the number it moves to (12 from 10, not 2 from 35).
Where the instruction holds no number, the steps are free.

The search's change grammar allows only these steps (:mod:`csgpt.edit.edit`): the model still chooses
which number moves, which way and by which of them, but not a size no one asked for.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from itertools import combinations

from csgpt.script.writer import format_number

__all__ = ["instruction_numbers", "steps_for"]

_NUMBER = re.compile(r"\d+(?:\.\d+)?", re.ASCII)


def instruction_numbers(instruction: str) -> tuple[float, ...]:
    """The numbers the instruction writes, in its order (signs left out: a step's sign is the model's to choose)."""
    return tuple(float(m) for m in _NUMBER.findall(instruction))


def steps_for(numbers: Sequence[float], old: float) -> tuple[str, ...]:
    """The steps a number ``old`` may move by, written as the answer writes them, smallest first (none is zero)."""
    sizes = [size for n in numbers for size in (n, n / 2)]
    # to a number (12 mm thick; across, its half): the move from ``old``, where it is a step to a nearby number
    sizes += [abs(to - old) for n in numbers for to in (n, n / 2) if abs(to - old) < to]
    sizes += [size for a, b in combinations(numbers, 2) for size in (abs(a - b), abs(a - b) / 2)]
    written = {format_number(size) for size in sizes}
    return tuple(sorted((w for w in written if float(w) > 0), key=float))
