"""The reuse rules: which surfaces a completion builds on, and when it has used them all.

A completion must use every surface of its input's reuse line (or of the names a user gives in
its place): some cell of the completion has a half-space on it. Surfaces are named as the input
script names them; each named surface counts once.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import Surface
from csgpt.script.model import Script

__all__ = ["named_surfaces", "undefined_names", "unused_surfaces"]


def unused_surfaces(cells: Iterable[Cell], reuse: Sequence[Surface]) -> list[Surface]:
    """The surfaces of ``reuse`` that no cell of ``cells`` uses, in ``reuse``'s order."""
    used = {s for c in cells for s in c.surfaces}
    return [s for s in reuse if s not in used]


def undefined_names(script: Script, names: Iterable[str]) -> list[str]:
    """The names that are none of the script's surfaces, in their order."""
    return [n for n in names if n not in script.names]


def named_surfaces(script: Script, names: Iterable[str]) -> tuple[Surface, ...]:
    """The script's surfaces that ``names`` name, each once, in the order first named.

    Raises:
        KeyError: a name is none of the script's surfaces (see :func:`undefined_names`).
    """
    return tuple(dict.fromkeys(script.names[n] for n in names))
