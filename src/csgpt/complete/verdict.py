"""Whether a candidate completion is acceptable: parsed by the safe reader, then checked exactly.

A candidate passes when it parses as a completion of the input, every cell of it is bounded and
non-empty, no cell of it overlaps another cell of the part, every cell of it is joined (through
contacts of positive area) to the input, and it uses every surface of the reuse line (from the
side away from the input, when it is to be built on those faces: :func:`csgpt.script.reuse.input_sides`).
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

from csgpt.csg import tolerances
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import Surface
from csgpt.csg.volume import cell_volume
from csgpt.errors import CsgptError, ScriptError
from csgpt.script import Script, read_completion
from csgpt.script.reuse import off_side, unused_surfaces

__all__ = [
    "CHECKS",
    "CellFault",
    "FaultKind",
    "Verdict",
    "cell_fault",
    "judge",
    "judge_script",
    "near_cells",
    "side_problem",
    "under_faces",
    "under_problem",
]

CHECKS = ("parses", "cells_valid", "overlap_free", "connected", "reuse_used")
"""What a candidate is checked for, in the order the checks run."""


@dataclass(frozen=True)
class Verdict:
    """What the checks found in one candidate.

    Attributes:
        script: the parsed completion, or None when it did not parse.
        checks: each check of :data:`CHECKS` that ran, and whether it passed.
        problems: why it failed, one sentence per failed check; empty when it passed.
    """

    script: Script | None
    checks: dict[str, bool] = field(default_factory=dict)
    problems: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        return not self.problems and all(self.checks.get(c, False) for c in CHECKS)


def _names(script: Script) -> dict[Surface, str]:
    return {s: n for n, s in script.names.items()}


def judge(
    text: str,
    context: Script,
    reuse: Sequence[Surface],
    finished: bool = True,
    closed: Collection[Halfspace] = frozenset(),
    part: Sequence[Cell] | None = None,
) -> Verdict:
    """Check one candidate completion of ``context``.

    Args:
        text: the candidate (untrusted model output).
        context: the input part, as read (its ``names`` are the names the prompt used).
        reuse: the surfaces the completion must use.
        finished: whether the model ended it (False: it ran into the token limit).
        closed: the input's side of the faces it is built on (see
            :func:`csgpt.script.reuse.input_sides`): no cell of it may take one but as a bound
            beyond another (:func:`csgpt.script.reuse.off_side`), nor lie in all of them.
        part: the input's cells it is checked against when the prompt showed only some of them
            (or a box around them); None: ``context``'s. Only those near it are checked.
    """
    if not finished:
        return Verdict(None, {"parses": False}, ("it did not end within the token limit",))
    try:
        script = read_completion(text, context)
    except ScriptError as e:
        return Verdict(None, {"parses": False}, (f"it does not parse: {e.reason} (line {e.line})",))
    return judge_script(script, context, reuse, closed, part)


def judge_script(
    script: Script,
    context: Script,
    reuse: Sequence[Surface],
    closed: Collection[Halfspace] = frozenset(),
    part: Sequence[Cell] | None = None,
) -> Verdict:
    """Check a completion already read (its cells in ``script``), as :func:`judge` does the rest."""
    from csgpt.cad.checks import check_cells  # the core, or the CAD kernel for general planes

    checks: dict[str, Any] = {"parses": True}
    problems = []
    whole = context.cells if part is None else tuple(part)
    shown = list(range(len(whole))) if part is None else near_cells(whole, script.cells)
    n = len(shown)
    number = [*shown, *range(len(whole), len(whole) + len(script.cells))]  # each checked cell's index in the part

    def named(i: int) -> str:
        return f"C{number[i] + 1}"

    try:
        report = check_cells(tuple(whole[i] for i in shown) + script.cells)
    except CsgptError as e:
        return Verdict(script, {**checks, "cells_valid": False}, (f"its cells cannot be checked: {e}",))
    bad = [named(n + i) for i in range(len(script.cells)) if not _sound(report.bounded[n + i], report.volumes[n + i])]
    checks["cells_valid"] = not bad
    if bad:
        problems.append(f"cells {', '.join(bad)} are unbounded or empty")
    overlaps = [(i, j) for i, j in report.overlaps if j >= n]
    checks["overlap_free"] = not overlaps
    if overlaps:
        (i, j), v = overlaps[0], report.overlaps[overlaps[0]]
        problems.append(f"{len(overlaps)} overlapping pairs, e.g. {named(i)} and {named(j)} share {v:.4g} mm^3")
    loose = sorted(named(i) for group in report.components if min(group) >= n for i in group)
    checks["connected"] = not loose
    if loose:
        problems.append(f"cells {', '.join(loose)} do not touch the input")
    unused = [_names(context).get(s, "?") for s in unused_surfaces(script.cells, reuse)]
    beside = off_side(script.cells, closed)
    under = under_faces(script.cells, closed)
    checks["reuse_used"] = not unused and not beside and not under
    if unused:
        problems.append(f"it does not use {', '.join(unused)} of the reuse line")
    if beside:
        problems.append(f"it is built beside the faces, not on them: {side_problem(beside, context, len(whole))}")
    elif under:
        problems.append(
            f"it is built under the faces, not on them: {under_problem(under, closed, context, len(whole))}"
        )
    return Verdict(script, checks, tuple(problems))


def near_cells(cells: Sequence[Cell], new: Sequence[Cell]) -> list[int]:
    """The indices of the ``cells`` whose boxes meet the box of a ``new`` cell: the only ones it
    could overlap or touch (a box of planes and inside cylinders holds its cell, see
    :func:`csgpt.csg.aligned.axis_box`)."""
    from csgpt.csg.aligned import axis_box

    boxes = [axis_box(c) for c in new]

    def meets(cell: Cell) -> bool:
        box = axis_box(cell)
        return any(
            all(
                lo <= b_hi + tolerances.LENGTH and b_lo <= hi + tolerances.LENGTH
                for (lo, hi), (b_lo, b_hi) in zip(box, b)
            )
            for b in boxes
        )

    return [i for i, c in enumerate(cells) if meets(c)]


def side_problem(beside: Sequence[tuple[int, Halfspace]], context: Script, first: int) -> str:
    """Which cells take the input's side of which reuse surface (``first``: the first cell's number less one)."""
    names = _names(context)
    sign = {1: "+", -1: "-"}
    return ", ".join(
        f"C{first + i + 1} takes {sign[h.sense]}{names.get(h.surface, '?')}, the input's side" for i, h in beside
    )


def under_faces(cells: Sequence[Cell], closed: Collection[Halfspace]) -> list[tuple[int, float]]:
    """The cells (by index) with volume on the input's side of every face built on at once (in all
    the ``closed`` half-spaces), each with that volume.

    A cell that takes none of the closed half-spaces may still lie there: under a top face, beside
    the part, when it does not touch the face at all. Built on a top face, every cell lies above
    it; on a top and a side face, each lies above the top or beyond the side. A cell the exact
    core does not read (a general cylinder) is not judged.
    """
    if not closed:
        return []
    under = Cell(tuple(closed))
    found = []
    for i, cell in enumerate(cells):
        both = cell & under
        if both.core_supported and (volume := cell_volume(both)) > tolerances.VOLUME:
            found.append((i, volume))
    return found


def under_problem(
    under: Sequence[tuple[int, float]], closed: Collection[Halfspace], context: Script, first: int
) -> str:
    """Which cells lie on the input's side of the faces, and how much (``first`` as in :func:`side_problem`)."""
    names = _names(context)
    sides = " and ".join(sorted(f"{'+' if h.sense > 0 else '-'}{names.get(h.surface, '?')}" for h in closed))
    return ", ".join(f"C{first + i + 1} has {v:.4g} mm^3 on the input's side ({sides})" for i, v in under)


FaultKind = Literal["unbounded", "empty", "overlap", "apart"]
"""What is wrong with a new cell (see :class:`CellFault`)."""


@dataclass(frozen=True)
class CellFault:
    """What is wrong with a new cell next to the cells before it.

    Attributes:
        kind: ``unbounded``, ``empty``, ``overlap`` or ``apart`` (it touches none of them).
        overlaps: the indices of the cells it overlaps.
    """

    kind: FaultKind
    overlaps: tuple[int, ...] = ()

    def __str__(self) -> str:
        if self.kind == "overlap":
            return f"the cell overlaps {', '.join(f'C{i + 1}' for i in self.overlaps)}"
        return {
            "unbounded": "the cell is unbounded",
            "empty": "the cell is empty",
            "apart": "the cell touches no cell before it",
        }[self.kind]


def cell_fault(cell: Cell, before: Sequence[Cell]) -> CellFault | None:
    """What keeps a new cell from following the cells ``before`` it, or None when it can.

    It can when it is bounded and non-empty, overlaps none of them, and shares a boundary patch
    of positive area with at least one (a first cell, with none before it, need touch nothing):
    the checks of :func:`judge`, made as each cell is written, within a tenth of a part's budget
    of work.

    Raises:
        GeometryError: the cell cannot be judged (the CAD kernel fails on it, or it would take
            more work than its budget: :class:`csgpt.csg.work.WorkLimitError`).
    """
    if not (cell.core_supported and all(c.core_supported for c in before)):
        return _kernel_fault(cell, before)
    from csgpt.csg.aligned import align
    from csgpt.csg.contact import boxes_touch, contact_area
    from csgpt.csg.volume import is_bounded, overlap_volume
    from csgpt.csg.work import MAX_WORK, bounded, check_cylinder_counts

    check_cylinder_counts([cell])
    with bounded("the new cell", MAX_WORK // 10):
        if not is_bounded(cell):
            return CellFault("unbounded")
        if cell_volume(cell) <= tolerances.VOLUME:
            return CellFault("empty")
        box, overlaps, touches = align(cell), [], False
        for i, other in enumerate(before):
            if not boxes_touch(box, align(other)):
                continue
            if overlap_volume(cell, other) > tolerances.VOLUME:
                overlaps.append(i)
            elif not touches:
                touches = contact_area(cell, other) > tolerances.AREA
    return _fault(True, None, overlaps, touches or not before)


def _kernel_fault(cell: Cell, before: Sequence[Cell]) -> CellFault | None:
    from csgpt.cad.checks import check_cells

    report = check_cells([*before, cell])
    n = len(before)
    overlaps = [i for i, j in report.overlaps if j == n]
    touches = not before or any(j == n for _, j in report.contacts)
    return _fault(report.bounded[n], report.volumes[n], overlaps, touches)


def _sound(bounded: bool, volume: float) -> bool:
    """Whether a cell of these checks is bounded and non-empty (an infinite volume is unbounded,
    whatever the CAD kernel says of its bounds)."""
    return bounded and tolerances.VOLUME < volume < math.inf


def _fault(bounded: bool, volume: float | None, overlaps: Sequence[int], touches: bool) -> CellFault | None:
    """The fault of a cell from its checks; ``volume`` None: not measured (the cell was found non-empty)."""
    if not bounded or volume == math.inf:
        return CellFault("unbounded")
    if volume is not None and volume <= tolerances.VOLUME:
        return CellFault("empty")
    if overlaps:
        return CellFault("overlap", tuple(overlaps))
    return None if touches else CellFault("apart")
