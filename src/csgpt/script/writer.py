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
  (``40.0``, ``12.5``, ``-3.25``) and no ``-0.0``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import Surface, parameters

__all__ = ["format_number", "reused_surfaces", "write_pair", "write_script"]

DECIMALS = 6


def format_number(x: float) -> str:
    """A number as the script format writes it."""
    text = f"{round(float(x), DECIMALS):.{DECIMALS}f}".rstrip("0")
    if text.endswith("."):
        text += "0"
    return "0.0" if text == "-0.0" else text


class _Names:
    """Names for surfaces and cells, handed out in order of first use."""

    def __init__(self, surfaces: Iterable[Surface] = (), cells: int = 0) -> None:
        self.surfaces: dict[Surface, str] = {}
        for s in surfaces:
            self.surfaces.setdefault(s, f"S{len(self.surfaces) + 1}")
        self.cells = cells

    def write_cells(self, cells: Sequence[Cell]) -> list[str]:
        lines = []
        for cell in cells:
            for s in cell.surfaces:
                if s not in self.surfaces:
                    name = self.surfaces[s] = f"S{len(self.surfaces) + 1}"
                    args = ", ".join(f"{k}={format_number(v)}" for k, v in parameters(s).items())
                    lines.append(f"{name} = openmc.{type(s).__name__}({args})")
            self.cells += 1
            region = " & ".join(f"{'+' if h.sense > 0 else '-'}{self.surfaces[h.surface]}" for h in cell.halfspaces)
            lines.append(f"C{self.cells} = openmc.Cell(region={region})")
        return lines


def _header(reuse: Sequence[Surface], text: str | None, names: _Names) -> list[str]:
    lines = []
    if reuse:
        lines.append("# reuse: " + " ".join(names.surfaces[s] for s in reuse))
    if text is not None:
        if "\n" in text or "\r" in text:
            raise ValueError(f"a script's text must be one line, got {text!r}")
        lines.append(f"# text: {text}")
    return lines


def write_script(cells: Sequence[Cell], reuse: Sequence[Surface] = (), text: str | None = None) -> str:
    """A full script (with ``import openmc``) for a part.

    Raises:
        ValueError: a reuse surface is not used by any cell, or the text has a line break.
    """
    names = _Names()
    body = names.write_cells(cells)
    missing = [s for s in reuse if s not in names.surfaces]
    if missing:
        raise ValueError(f"reuse surfaces {missing} are not used by any cell")
    return "\n".join([*_header(reuse, text, names), "import openmc", *body]) + "\n"


def reused_surfaces(input_cells: Sequence[Cell], output_cells: Sequence[Cell]) -> tuple[Surface, ...]:
    """The input's surfaces that the output uses, in the input's numbering order."""
    used = {s for c in output_cells for s in c.surfaces}
    return tuple(s for s in dict.fromkeys(s for c in input_cells for s in c.surfaces) if s in used)


def write_pair(input_cells: Sequence[Cell], output_cells: Sequence[Cell], text: str | None = None) -> tuple[str, str]:
    """The input script (with its reuse line) and the output script of a training pair."""
    reuse = reused_surfaces(input_cells, output_cells)
    input_text = write_script(input_cells, reuse, text)
    names = _Names((s for c in input_cells for s in c.surfaces), cells=len(input_cells))
    output_text = "\n".join(names.write_cells(output_cells)) + "\n"
    return input_text, output_text
