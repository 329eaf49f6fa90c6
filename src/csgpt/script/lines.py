"""The lines of the script format: how each one is named, what it holds, and how it is told apart.

A script holds one statement a line. A surface line ``S<n> = openmc.<Type>(<keyword>=<number>, ...)``
takes its type's keywords in OpenMC's order (:data:`SURFACE_KEYWORDS`); a cell line
``C<n> = openmc.Cell(region=+S1 & -S2)`` intersects half-spaces of surfaces named before it. A cell
line starts with ``C`` and no other line does, so a line's first character tells a cell from
everything else (:func:`is_cell_line`); the header's comment lines are :mod:`csgpt.script.header`'s.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import fields

from csgpt.csg.surfaces import SURFACE_TYPES

__all__ = [
    "CELL_NAME",
    "OPEN_CELL_LINE",
    "REFERENCE",
    "SURFACE_KEYWORDS",
    "SURFACE_LINE",
    "SURFACE_NAME",
    "cell_line",
    "ends_with_cell",
    "is_cell_line",
]

SURFACE_NAME = re.compile(r"S[1-9][0-9]*")
CELL_NAME = re.compile(r"C[1-9][0-9]*")

SURFACE_KEYWORDS: dict[str, tuple[str, ...]] = {
    kind: tuple(f.name for f in fields(cls)) for kind, cls in SURFACE_TYPES.items()
}
"""The keywords of each surface type, by its OpenMC name, in the order a surface line writes them."""

SURFACE_LINE = re.compile(r"S([1-9][0-9]*) = ")
"""The start of a surface line; its group is the surface's number."""

REFERENCE = re.compile(r"([+-])S(\d+)")
"""A half-space in a cell's region: its sign and its surface's number."""

OPEN_CELL_LINE = re.compile(r"C\d+ = openmc\.Cell\(region=(?P<refs>(?:[+-]S\d+ & )*)(?P<sign>[+-])S(?P<digits>\d*)")
"""A cell line being written, up to a reference: the whole references before it (``refs``), and its
sign and digits so far."""


def cell_line(number: int, halfspaces: Iterable[tuple[int, str]]) -> str:
    """The line of cell ``C<number>`` whose region intersects ``(sense, surface name)`` half-spaces."""
    region = " & ".join(f"{'+' if sense > 0 else '-'}{name}" for sense, name in halfspaces)
    return f"C{number} = openmc.Cell(region={region})"


def is_cell_line(line: str) -> bool:
    """Whether a line, or the beginning of one, is a cell line: it starts with ``C``."""
    return line.startswith("C")


def ends_with_cell(text: str) -> bool:
    """Whether a text ends with a whole cell line (and its line break)."""
    return text.endswith("\n") and is_cell_line(text.splitlines()[-1])
