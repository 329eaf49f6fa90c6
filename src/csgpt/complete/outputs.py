"""Writing a completion to a folder: the completion, the full part, a picture, a STEP file and a report.

The files are written into a temporary folder beside the output folder and moved in only when all
of them are written, so an output folder holds a whole result or nothing new.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from csgpt.complete.complete import Completion
from csgpt.render.png import write_png
from csgpt.render.views import render as draw

__all__ = ["OUTPUT_FILES", "completion_report", "staged_outputs", "write_outputs"]

OUTPUT_FILES = ("input.py", "completion.py", "part.py", "part.png", "part.step", "report.json")


def completion_report(result: Completion) -> dict[str, Any]:
    """The result as plain data: settings, the chosen candidate and every candidate's verdict."""
    return {
        "reuse": list(result.reuse_names),
        "text": result.text,
        "settings": result.settings,
        "seconds": round(result.seconds, 3),
        "timed_out": result.timed_out,
        "input_cells": {"prompted": len(result.input.cells), "whole": len(result.part_input_cells)},
        "passed": result.best is not None,
        "best": result.candidates.index(result.best) if result.best else None,
        "note": result.note,
        "why_none": result.why_none() or None,
        "unjudged": result.unjudged,
        "candidates": [
            {
                "log_prob": round(c.log_prob, 4),
                "tokens": c.tokens,
                "passed": c.passed,
                "redraws": c.redraws,
                "unjudged": c.unjudged,
                "cut_short": c.cut_short,
                "follows": c.follows,
                "overhang": None if c.overhang is None else round(c.overhang, 6),
                "trimmed": None if c.trimmed is None else round(c.trimmed, 6),
                "checks": c.verdict.checks,
                "problems": list(c.problems),
                "text": c.text,
            }
            for c in result.candidates
        ],
    }


def write_outputs(result: Completion, folder: str | Path, render: bool = True, step: bool = True) -> dict[str, Path]:
    """Write the files of :data:`OUTPUT_FILES` for a result whose best candidate passed.

    Raises:
        CsgptError: no candidate passed (nothing is written), or the picture or STEP could not be made.
    """
    from csgpt.cad.export import export_part

    completion = result.completion_script()  # raises when none passed
    with staged_outputs(folder) as (staged, written):
        (staged / "input.py").write_text(result.input_script, encoding="utf-8")
        (staged / "completion.py").write_text(completion, encoding="utf-8")
        (staged / "part.py").write_text(result.full_script(), encoding="utf-8")
        if render:
            write_png(draw(result.part_input_cells, result.cells), staged / "part.png")
        if step:
            export_part(result.part_input_cells, result.cells, staged / "part.step")
        (staged / "report.json").write_text(json.dumps(completion_report(result), indent=1) + "\n")
    return written


@contextmanager
def staged_outputs(folder: str | Path) -> Iterator[tuple[Path, dict[str, Path]]]:
    """A temporary folder beside ``folder`` to write a result's files into, and the files moved in.

    The files written into the temporary folder are moved into ``folder`` (made if missing) once
    the block ends without an error, and listed, by name, in the dict yielded with it; on an
    error nothing is moved.
    """
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    written: dict[str, Path] = {}
    with tempfile.TemporaryDirectory(prefix=".csgpt-", dir=out) as tmp:
        staged = Path(tmp)
        yield staged, written
        for path in sorted(staged.iterdir()):
            target = out / path.name
            shutil.move(str(path), target)
            written[path.name] = target
