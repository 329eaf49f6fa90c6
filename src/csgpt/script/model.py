"""What a script holds: cells, the surfaces a completion must reuse, and an optional text."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from csgpt.csg.cells import Cell, Part
from csgpt.csg.surfaces import Surface

__all__ = ["Script"]


@dataclass(frozen=True)
class Script:
    """A parsed or to-be-written script.

    Attributes:
        cells: the cells, in script order.
        reuse: surfaces named on the ``# reuse:`` line.
        text: the ``# text:`` line, if any.
        names: the names the script gave its surfaces, when it was read (not compared).
    """

    cells: tuple[Cell, ...]
    reuse: tuple[Surface, ...] = ()
    text: str | None = None
    names: Mapping[str, Surface] = field(default_factory=lambda: MappingProxyType({}), compare=False, repr=False)

    @property
    def part(self) -> Part:
        return Part(self.cells)
