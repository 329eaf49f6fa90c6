"""Whether an edit's answer is a sound part, and how close it is to the edit that was wanted.

:func:`judge_edit` is what every answer must pass: its remove line and added cells (or its change
line and changed surfaces) read against the part, it changes something, and the part after it is
a valid part (cells bounded, non-empty, none overlapping, all one piece). :func:`score_edit`
compares a result with a target edit (an edit row of ``csgpt dataset --edits``): whether it is the
same part, and which of the cells the target keeps it kept exactly. A cell the target keeps and
the answer removed is damage to a feature the instruction did not name, and is listed by name.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from csgpt.csg import tolerances
from csgpt.csg.cells import Cell
from csgpt.dataset.edits import cell_key
from csgpt.errors import CsgptError, ScriptError
from csgpt.script import Script, read_script
from csgpt.script.edits import EditAnswer, read_edit_answer

__all__ = ["EDIT_CHECKS", "EditScore", "EditVerdict", "judge_edit", "score_edit"]

EDIT_CHECKS = ("parses", "changes", "cells_valid", "overlap_free", "connected")
"""The checks of an edit's answer, in order: it reads; the part after it is not the part before it
(cells compared by value); the cells after it are bounded and non-empty; none overlap; they are
one piece."""


@dataclass(frozen=True)
class EditVerdict:
    """What the checks said of one answer: the answer as read (None when it did not read), each check and why."""

    answer: EditAnswer | None
    checks: dict[str, bool]
    problems: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        return all(self.checks.get(name, False) for name in EDIT_CHECKS)


def judge_edit(text: str, part: Script) -> EditVerdict:
    """Check one answer (untrusted model output) of an edit of ``part``."""
    from csgpt.cad.checks import check_cells

    try:
        answer = read_edit_answer(text, part)
    except ScriptError as e:
        return EditVerdict(None, {"parses": False}, (f"it does not read: {e.reason}",))
    cells = answer.cells
    checks = {"parses": True, "changes": sorted(map(cell_key, cells)) != sorted(map(cell_key, part.cells))}
    if not checks["changes"]:
        if answer.changed:
            why = "it gives the surfaces it changes their old numbers"
        else:
            why = "it adds back the cells it removes" if answer.removed else "it removes nothing and adds nothing"
        return EditVerdict(answer, checks, (why,))
    if not cells:
        return EditVerdict(answer, {**checks, "cells_valid": False}, ("it removes every cell",))
    try:
        report = check_cells(cells)
    except CsgptError as e:
        return EditVerdict(answer, {**checks, "cells_valid": False}, (f"its cells cannot be checked: {e}",))
    n, problems = len(answer.kept.cells), []
    bad = [i for i in range(n, len(cells)) if not report.bounded[i] or report.volumes[i] <= tolerances.VOLUME]
    checks["cells_valid"] = not bad
    if bad:
        problems.append("added cells " + ", ".join(f"C{i + 1}" for i in bad) + " are unbounded or empty")
    checks["overlap_free"] = not report.overlaps
    if report.overlaps:
        problems.append(f"{len(report.overlaps)} pairs of cells overlap")
    checks["connected"] = report.connected
    if not report.connected:
        problems.append(f"the part after it is {len(report.components)} pieces that do not touch")
    return EditVerdict(answer, checks, tuple(problems))


@dataclass(frozen=True)
class EditScore:
    """A result against its target edit.

    Attributes:
        exact: the result is the target part: the same cells by value (any order).
        kept: of the cells the target keeps, how many the result kept unchanged.
        to_keep: how many cells the target keeps.
        damaged: the names (in the part before) of the cells the target keeps and the result did not.
    """

    exact: bool
    kept: int
    to_keep: int
    damaged: tuple[str, ...] = field(default=())


def score_edit(result: Sequence[Cell] | None, row: dict[str, Any]) -> EditScore:
    """Score the cells after an edit (None: none passed) against an edit row's ``before``, ``after`` and ``kept``."""
    before = read_script(row["before"]).cells
    target = read_script(row["after"]).cells
    wanted = [int(name[1:]) - 1 for name in row["kept"]]
    if result is None:
        return EditScore(False, 0, len(wanted), tuple(row["kept"]))
    have: dict[Any, int] = {}
    for cell in result:
        have[cell_key(cell)] = have.get(cell_key(cell), 0) + 1
    exact = sorted(map(cell_key, result)) == sorted(map(cell_key, target))
    damaged = []
    for i in wanted:
        k = cell_key(before[i])
        if have.get(k, 0) > 0:
            have[k] -= 1
        else:
            damaged.append(f"C{i + 1}")
    return EditScore(exact, len(wanted) - len(damaged), len(wanted), tuple(damaged))
