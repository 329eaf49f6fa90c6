"""Writing an edit to a folder: the part before and after as scripts, a picture of both, a STEP file, a report.

As a completion's files are, they are staged beside the output folder and moved in only once all
are written (:func:`csgpt.complete.outputs.staged_outputs`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from csgpt.complete.outputs import staged_outputs
from csgpt.edit.edit import EditResult
from csgpt.render.png import write_png
from csgpt.render.views import render as draw
from csgpt.script import write_script

__all__ = ["EDIT_FILES", "edit_report", "write_edit_outputs"]

EDIT_FILES = ("before.py", "after.py", "edit.png", "after.step", "report.json")


def edit_report(result: EditResult) -> dict[str, Any]:
    """The result as plain data: the instruction, settings, what the edit removed and added, every answer's checks."""
    report: dict[str, Any] = {
        "instruction": result.instruction,
        "settings": result.settings,
        "seconds": round(result.seconds, 3),
        "timed_out": result.timed_out,
        "passed": result.passed,
        "why_none": result.why_none() or None,
        "best": result.candidates.index(result.best) if result.best else None,
        "candidates": [
            {
                "log_prob": round(c.log_prob, 4),
                "passed": c.passed,
                "stopped": c.stopped,
                "checks": c.verdict.checks,
                "problems": list(c.verdict.problems),
                "text": c.text,
            }
            for c in result.candidates
        ],
    }
    if result.passed:
        report["removed"] = list(result.removed)
        report["changed_surfaces"] = list(result.changed)
        report["added_cells"] = len(result.added)
        report["cells_before"], report["cells_after"] = len(result.before.cells), len(result.cells)
    return report


def picture(result: EditResult) -> Any:
    """The part before (grey) beside the part after, its added cells in colour: one RGB image."""
    import numpy as np

    before = draw(result.before.cells, ())
    after = draw(result.kept, result.added)
    gap = np.full((before.shape[0], 8, 3), 255, dtype=np.uint8)
    return np.concatenate([before, gap, after], axis=1)


def write_edit_outputs(
    result: EditResult, folder: str | Path, render: bool = True, step: bool = True
) -> dict[str, Path]:
    """Write the files of :data:`EDIT_FILES` (``before.py`` and ``after.py`` in the input's own frame).

    Raises:
        CsgptError: no answer passed (nothing is written), or the picture or STEP could not be made.
    """
    from csgpt.cad.export import export_part

    after = result.after_script()  # raises when none passed
    with staged_outputs(folder) as (staged, written):
        (staged / "before.py").write_text(write_script(result.own_frame(result.before.cells)), encoding="utf-8")
        (staged / "after.py").write_text(after, encoding="utf-8")
        if render:
            write_png(picture(result), staged / "edit.png")
        if step:
            export_part(result.own_frame(result.kept), result.own_frame(result.added), staged / "after.step")
        (staged / "report.json").write_text(json.dumps(edit_report(result), indent=1) + "\n")
    return written
