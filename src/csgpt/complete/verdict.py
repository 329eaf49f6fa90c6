"""Whether a candidate completion is acceptable: parsed by the safe reader, then checked exactly.

A candidate passes when it parses as a completion of the input, every cell of it is bounded and
non-empty, no cell of it overlaps another cell of the part, every cell of it is joined (through
contacts of positive area) to the input, and it uses every surface of the reuse line.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from csgpt.csg.surfaces import Surface
from csgpt.errors import CsgptError, ScriptError
from csgpt.script import Script, read_completion

__all__ = ["CHECKS", "Verdict", "judge"]

CHECKS = ("parses", "cells_valid", "overlap_free", "connected", "reuse_used")
"""What a candidate is checked for, in the order the checks run."""


@dataclass(frozen=True)
class Verdict:
    """What the checks found in one candidate.

    Attributes:
        script: the parsed completion, or None when it did not parse.
        checks: each check of :data:`CHECKS` that ran, and whether it passed.
        problems: why it failed, one sentence per failed check; empty when it passed.
        sound_cells: how many of its first cells are each bounded, non-empty and clear of every
            cell before them (where a resampling may start again).
    """

    script: Script | None
    checks: dict[str, bool] = field(default_factory=dict)
    problems: tuple[str, ...] = ()
    sound_cells: int = 0

    @property
    def passed(self) -> bool:
        return not self.problems and all(self.checks.get(c, False) for c in CHECKS)


def _names(script: Script) -> dict[Surface, str]:
    return {s: n for n, s in script.names.items()}


def judge(text: str, context: Script, reuse: Sequence[Surface], finished: bool = True) -> Verdict:
    """Check one candidate completion of ``context``.

    Args:
        text: the candidate (untrusted model output).
        context: the input part, as read (its ``names`` are the names the prompt used).
        reuse: the surfaces the completion must use.
        finished: whether the model ended it (False: it ran into the token limit).
    """
    from csgpt.convert.verify import check_cells  # the core, or the CAD kernel for general planes

    if not finished:
        return Verdict(None, {"parses": False}, ("it did not end within the token limit",))
    try:
        script = read_completion(text, context)
    except ScriptError as e:
        return Verdict(None, {"parses": False}, (f"it does not parse: {e.reason} (line {e.line})",))
    checks: dict[str, Any] = {"parses": True}
    problems = []
    n = len(context.cells)
    try:
        report = check_cells(context.cells + script.cells)
    except CsgptError as e:
        return Verdict(script, {**checks, "cells_valid": False}, (f"its cells cannot be checked: {e}",))
    bad = [f"C{n + i + 1}" for i in range(len(script.cells)) if not report.bounded[n + i] or report.volumes[n + i] <= 0]
    checks["cells_valid"] = not bad
    if bad:
        problems.append(f"cells {', '.join(bad)} are unbounded or empty")
    overlaps = [(i, j) for i, j in report.overlaps if j >= n]
    checks["overlap_free"] = not overlaps
    if overlaps:
        (i, j), v = overlaps[0], report.overlaps[overlaps[0]]
        problems.append(f"{len(overlaps)} overlapping pairs, e.g. C{i + 1} and C{j + 1} share {v:.4g} mm^3")
    loose = sorted(f"C{i + 1}" for group in report.components if min(group) >= n for i in group)
    checks["connected"] = not loose
    if loose:
        problems.append(f"cells {', '.join(loose)} do not touch the input")
    used = {s for c in script.cells for s in c.surfaces}
    unused = [_names(context).get(s, "?") for s in reuse if s not in used]
    checks["reuse_used"] = not unused
    if unused:
        problems.append(f"it does not use {', '.join(unused)} of the reuse line")
    sound = 0
    for i in range(n, n + len(script.cells)):
        if not report.bounded[i] or report.volumes[i] <= 0 or any(b == i for _, b in report.overlaps):
            break
        sound += 1
    return Verdict(script, checks, tuple(problems), sound)
