"""The reuse rules: which surfaces a completion builds on, and when it has used them all.

A completion must use every surface of its input's reuse line (or of the names a user gives in
its place): some cell of the completion has a half-space on it. Surfaces are named as the input
script names them; each named surface counts once.

A completion built *on* those faces, as a designer who picks a face means it, also stays off the
input's side of each: where every input cell bounded by a reuse surface lies on one side of it
(the top face of a plate, the outside of a shaft), no completion cell may take that side
(:func:`input_sides`). GEOUNED's training pairs do not keep to this: their completions often
share a surface sideways, the two cells side by side under one plane.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import Surface
from csgpt.script.model import Script

__all__ = ["input_sides", "named_surfaces", "off_side", "undefined_names", "unused_surfaces"]


def unused_surfaces(cells: Iterable[Cell], reuse: Sequence[Surface]) -> list[Surface]:
    """The surfaces of ``reuse`` that no cell of ``cells`` uses, in ``reuse``'s order."""
    used = {s for c in cells for s in c.surfaces}
    return [s for s in reuse if s not in used]


def input_sides(cells: Iterable[Cell], reuse: Sequence[Surface]) -> frozenset[Halfspace]:
    """The half-space of each reuse surface that holds the input, where the input is on one side of it.

    That is the side every cell of ``cells`` bounded by the surface takes. A surface the input
    bounds from both sides (a plane between two of its cells), or not at all, has none.
    """
    sides: dict[Surface, set[Halfspace]] = {s: set() for s in reuse}
    for cell in cells:
        for h in cell.halfspaces:
            if h.surface in sides:
                sides[h.surface].add(h)
    return frozenset(next(iter(hs)) for hs in sides.values() if len(hs) == 1)


def off_side(cells: Iterable[Cell], closed: Iterable[Halfspace]) -> list[tuple[int, Halfspace]]:
    """The cells (by index) that take one of the ``closed`` half-spaces (see :func:`input_sides`), with it."""
    shut = set(closed)
    return [(i, h) for i, c in enumerate(cells) for h in c.halfspaces if h in shut]


def undefined_names(script: Script, names: Iterable[str]) -> list[str]:
    """The names that are none of the script's surfaces, in their order."""
    return [n for n in names if n not in script.names]


def named_surfaces(script: Script, names: Iterable[str]) -> tuple[Surface, ...]:
    """The script's surfaces that ``names`` name, each once, in the order first named.

    Raises:
        KeyError: a name is none of the script's surfaces (see :func:`undefined_names`).
    """
    return tuple(dict.fromkeys(script.names[n] for n in names))
