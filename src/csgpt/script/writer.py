"""Writing parts and pairs in the script format.

The format, fixed once (the golden files under ``tests/script/golden`` hold examples):

* optional header comments, in this order: ``# reuse: S2 S6`` then ``# text: <one line>``;
* ``import openmc`` (full scripts only; a completion continues an input and has none);
* for each cell in order: first the surfaces it uses for the first time, one per line as
  ``S<n> = openmc.<Type>(<param>=<number>, ...)`` with OpenMC's keywords in OpenMC's order,
  then ``C<n> = openmc.Cell(region=<+|->S<i> & ...)`` with the cell's half-spaces in its order;
* surfaces and cells are numbered from 1 in order of first use; a completion continues both
  numberings of its input and refers to the input's surfaces by their names;
* numbers are written in fixed point, rounded to 6 decimals, with at least one decimal
  (``40.0``, ``12.5``, ``-3.25``) and no ``-0.0``;
* a general plane ``openmc.Plane(a=..., b=..., c=..., d=...)`` is written in canonical form
  (:func:`canonical_surface`): a unit normal whose first non-zero component is positive, at
  least two components non-zero (a plane across an axis is written as that axis's plane), and
  the half-spaces on it turned to match.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import Plane, Surface, XPlane, YPlane, ZPlane, parameters
from csgpt.script.header import header_lines
from csgpt.script.lines import cell_line

__all__ = [
    "canonical_cell",
    "canonical_surface",
    "format_number",
    "reused_surfaces",
    "write_pair",
    "write_script",
]

DECIMALS = 6

UNIT_SLACK = 2 * 10.0**-DECIMALS
"""A plane normal whose length is within this of 1 counts as unit and is not scaled again.

A unit normal rounded to :data:`DECIMALS` decimals is off by less than ``sqrt(3) / 2`` units
of the last decimal; normalising it again could move a last decimal, so a plane read back from
a script is written exactly as it was read.
"""


def format_number(x: float) -> str:
    """A number as the script format writes it."""
    text = f"{round(float(x), DECIMALS):.{DECIMALS}f}".rstrip("0")
    if text.endswith("."):
        text += "0"
    return "0.0" if text == "-0.0" else text


def _rounded(x: float) -> float:
    return round(x, DECIMALS) + 0.0  # + 0.0 turns -0.0 into 0.0


def canonical_surface(surface: Surface) -> tuple[Surface, int]:
    """The surface as the script writes it, and the sign (+1 or -1) that turns its half-spaces there.

    A general plane becomes a unit normal (scaled unless it is unit to within
    :data:`UNIT_SLACK`) and its offset, rounded to :data:`DECIMALS` decimals, turned so that
    its first non-zero component is positive: ``Plane(a=-2, b=0, c=2, d=4)`` is written
    ``Plane(a=0.707107, b=0.0, c=-0.707107, d=-1.414214)`` and its ``+`` side becomes ``-``. A
    plane whose rounded normal lies along an axis is that axis's plane. Every other surface is
    written as it is, with sign +1.

    Raises:
        ValueError: a general plane whose normal is zero or not finite.
    """
    if not isinstance(surface, Plane):
        return surface, 1
    length = math.sqrt(surface.a**2 + surface.b**2 + surface.c**2)
    if not (math.isfinite(length) and length > 0.0 and math.isfinite(surface.d)):
        raise ValueError(f"{surface!r} has no direction: its normal must be finite and non-zero")
    scale = 1.0 if abs(length - 1.0) <= UNIT_SLACK else 1.0 / length
    a, b, c, d = (_rounded(v * scale) for v in (surface.a, surface.b, surface.c, surface.d))
    sign = 1 if next(v for v in (a, b, c) if v != 0.0) > 0 else -1  # a unit normal has a component >= 0.57
    a, b, c, d = (sign * v + 0.0 for v in (a, b, c, d))
    normal = (a, b, c)
    if normal.count(0.0) == 2:
        axis = next(k for k, v in enumerate(normal) if v != 0.0)
        return (XPlane, YPlane, ZPlane)[axis](_rounded(d / normal[axis])), sign
    return Plane(a, b, c, d), sign


def canonical_cell(cell: Cell) -> Cell:
    """The cell with each surface as the script writes it (:func:`canonical_surface`): what reading
    its script back gives.

    Raises:
        ValueError: a general plane without a direction.
    """
    halfspaces = []
    for h in cell.halfspaces:
        surface, sign = canonical_surface(h.surface)
        halfspaces.append(Halfspace(surface, 1 if h.sense * sign > 0 else -1))
    return Cell(tuple(halfspaces))


class _Names:
    """Names for surfaces and cells, handed out in order of first use."""

    def __init__(self, surfaces: Iterable[Surface] = (), cells: int = 0) -> None:
        self.surfaces: dict[Surface, str] = {}  # by canonical surface
        for s in surfaces:
            self.surfaces.setdefault(canonical_surface(s)[0], f"S{len(self.surfaces) + 1}")
        self.cells = cells

    def name(self, surface: Surface) -> str:
        return self.surfaces[canonical_surface(surface)[0]]

    def knows(self, surface: Surface) -> bool:
        return canonical_surface(surface)[0] in self.surfaces

    def write_cells(self, cells: Sequence[Cell]) -> list[str]:
        lines = []
        for cell in map(canonical_cell, cells):
            for s in cell.surfaces:
                if s not in self.surfaces:
                    name = self.surfaces[s] = f"S{len(self.surfaces) + 1}"
                    args = ", ".join(f"{k}={format_number(v)}" for k, v in parameters(s).items())
                    lines.append(f"{name} = openmc.{type(s).__name__}({args})")
            self.cells += 1
            lines.append(cell_line(self.cells, ((h.sense, self.surfaces[h.surface]) for h in cell.halfspaces)))
        return lines


def write_script(cells: Sequence[Cell], reuse: Sequence[Surface] = (), text: str | None = None) -> str:
    """A full script (with ``import openmc``) for a part.

    Raises:
        ValueError: a reuse surface is not used by any cell, the text has a line break, or a
            general plane has no direction.
    """
    names = _Names()
    body = names.write_cells(cells)
    missing = [s for s in reuse if not names.knows(s)]
    if missing:
        raise ValueError(f"reuse surfaces {missing} are not used by any cell")
    header = header_lines([names.name(s) for s in reuse], text)
    return "\n".join([*header, "import openmc", *body]) + "\n"


def reused_surfaces(input_cells: Sequence[Cell], output_cells: Sequence[Cell]) -> tuple[Surface, ...]:
    """The input's surfaces that the output uses, in the input's numbering order.

    Surfaces compare as the script writes them, so a general plane the output writes with the
    opposite normal is still the input's plane.
    """
    used = {canonical_surface(s)[0] for c in output_cells for s in c.surfaces}
    first: dict[Surface, Surface] = {}  # each written surface and the input's first surface written so
    for s in (s for c in input_cells for s in c.surfaces):
        first.setdefault(canonical_surface(s)[0], s)
    return tuple(s for written, s in first.items() if written in used)


def write_pair(input_cells: Sequence[Cell], output_cells: Sequence[Cell], text: str | None = None) -> tuple[str, str]:
    """The input script (with its reuse line) and the output script of a training pair."""
    reuse = reused_surfaces(input_cells, output_cells)
    input_text = write_script(input_cells, reuse, text)
    names = _Names((s for c in input_cells for s in c.surfaces), cells=len(input_cells))
    output_text = "\n".join(names.write_cells(output_cells)) + "\n"
    return input_text, output_text
