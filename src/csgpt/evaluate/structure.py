"""A completion's structure: its script with every number masked, compared with the ground truth's.

The paper compares a completion with its ground truth as text: "same structure" when the two
are equal once every number is masked, "same parameters" when they are equal with the numbers.
Here both completions are first written the way the script writer would write them after their
input (:mod:`csgpt.script.writer`): references to the input's surfaces keep the input's names,
the completion's new surfaces are numbered in order of first use after the input's, and cells
after the input's cells. So a completion that names its surfaces differently, or defines them in
another order, has the same structure; one that lists its cells or a cell's half-spaces in
another order does not (the paper's comparison is textual, and so is this one).

Surfaces are compared by value: a completion that defines a new surface equal to an input
surface uses that input surface, and two equal new surfaces are one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import Surface, parameters

__all__ = ["PARAMETER_TOLERANCE", "Form", "completion_form", "same_parameters", "same_structure"]

PARAMETER_TOLERANCE = 0.01
"""Two parameters of corresponding surfaces are the same when they differ by at most this (mm).

The script format writes 6 decimals; a model that writes a dimension to a hundredth of a mm has
it right. General planes' normal components (unitless) are held to the same bound.
"""

MASK = "#"


@dataclass(frozen=True)
class Form:
    """A completion as the writer would write it after its input.

    Attributes:
        lines: its lines with every number masked as ``#``, e.g.
            ``S7 = openmc.ZCylinder(x0=#, y0=#, r=#)`` and ``C2 = openmc.Cell(region=-S7 & +S6 & -S8)``.
        new_surfaces: its surfaces that the input does not have, in order of first use.
    """

    lines: tuple[str, ...]
    new_surfaces: tuple[Surface, ...]


def completion_form(cells: Sequence[Cell], input_names: Mapping[str, Surface], input_cells: int) -> Form:
    """The form of ``cells`` completing an input whose surfaces are ``input_names`` and that has ``input_cells`` cells.

    Args:
        cells: the completion's cells, in order.
        input_names: the input script's surface names (a read script's ``names``).
        input_cells: how many cells the input has (the completion's cells are numbered after them).
    """
    names: dict[Surface, str] = {}
    for name, surface in input_names.items():
        names.setdefault(surface, name)
    next_number = 1 + max((int(n[1:]) for n in input_names), default=0)
    new: list[Surface] = []
    lines: list[str] = []
    for index, cell in enumerate(cells, start=input_cells + 1):
        for s in cell.surfaces:
            if s not in names:
                names[s] = f"S{next_number + len(new)}"
                new.append(s)
                masked = ", ".join(f"{k}={MASK}" for k in parameters(s))
                lines.append(f"{names[s]} = openmc.{type(s).__name__}({masked})")
        region = " & ".join(f"{'+' if h.sense > 0 else '-'}{names[h.surface]}" for h in cell.halfspaces)
        lines.append(f"C{index} = openmc.Cell(region={region})")
    return Form(tuple(lines), tuple(new))


def same_structure(a: Form, b: Form) -> bool:
    """Whether two completions of one input are equal once every number is masked."""
    return a.lines == b.lines


def same_parameters(a: Form, b: Form, tolerance: float = PARAMETER_TOLERANCE) -> bool:
    """Whether two completions of one input have the same structure and every number within ``tolerance``."""
    if not same_structure(a, b):
        return False
    return all(
        math.isclose(x, y, rel_tol=0.0, abs_tol=tolerance)
        for s, t in zip(a.new_surfaces, b.new_surfaces)
        for x, y in zip(parameters(s).values(), parameters(t).values())
    )
