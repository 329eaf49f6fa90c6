"""Writing edit triples: the part before and after each edit as STEP files, and ``edits.jsonl``.

Triple ``i`` of seed ``s`` (:func:`csgpt.synth.edits.draw_edit`) is built as ``csgpt synth``
builds a part: each recipe fused and cut on the CAD kernel, checked (one valid solid of aligned
planes and cylinders) and written with a fixed header, so the same ``n`` and seed give the same
bytes. Every triple gets one line in ``edits.jsonl``: written (both files, the family, the edit
kind, the parameter path and its old and new values, the instruction's phrasings, both parts'
parameters) or failed with its reason, and then neither file is left behind. A stopped run
started again keeps the triples its manifest holds and makes the rest.

The files are ``edit-000012-before.step`` and ``edit-000012-after.step``; ``csgpt convert``
converts them like any other STEP files, and :func:`csgpt.dataset.edits.build_edit_rows` joins
the conversions back to their triples.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from csgpt.errors import CsgptError
from csgpt.synth.edits import Edit, draw_edit
from csgpt.synth.families import check
from csgpt.synth.resumable import read_records, write_indexed

__all__ = [
    "EDITS_MANIFEST",
    "EditSummary",
    "edit_names",
    "read_edits_manifest",
    "synthesize_edits",
    "write_edit",
    "write_triple",
]

EDITS_MANIFEST = "edits.jsonl"


def edit_names(index: int) -> tuple[str, str]:
    """The file names of triple ``index``: the part before the edit, and after."""
    return f"edit-{index:06d}-before.step", f"edit-{index:06d}-after.step"


def write_edit(seed: int, index: int, out_dir: str | Path) -> dict[str, Any]:
    """Make triple ``index`` of ``seed`` in ``out_dir``; returns its manifest record (never raises for a bad triple)."""
    before, after = edit_names(index)
    try:
        edit = draw_edit(seed, index)
    except CsgptError as e:
        return {"index": index, "seed": seed, "before": before, "after": after, "status": "failed", "reason": str(e)}
    return {**write_triple(edit, index, out_dir), "seed": seed}


def write_triple(edit: Edit, index: int, out_dir: str | Path) -> dict[str, Any]:
    """Write one edit's two parts as triple ``index`` in ``out_dir``; returns its manifest record (without the seed).

    Never raises for a part the kernel cannot make: the record says why, and neither file is left.
    """
    from OCP.Message import Message, Message_PrinterOStream

    from csgpt.synth.generate import build_solid, solid_problems, write_step

    Message.DefaultMessenger_s().RemovePrinters(Message_PrinterOStream.get_type_descriptor_s())
    out = Path(out_dir)
    names = edit_names(index)
    record: dict[str, Any] = {
        "index": index,
        "before": names[0],
        "after": names[1],
        "status": "failed",
        "family": edit.family,
        "kind": edit.kind,
        "parameter": edit.parameter,
        "old": edit.old,
        "new": edit.new,
        "instructions": list(edit.instructions),
        "params": edit.before,
        "after_params": edit.after,
    }
    try:
        shapes = [build_solid(check(edit.family, p)) for p in (edit.before, edit.after)]
        problems = [f"{which}: {p}" for which, s in zip(("before", "after"), shapes) for p in solid_problems(s)]
        if problems:
            record["reason"] = "; ".join(problems)
        else:
            for shape, name in zip(shapes, names):
                write_step(shape, out / name, Path(name).stem)
            record["status"] = "written"
    except CsgptError as e:
        record["reason"] = str(e)
    except Exception as e:  # a kernel failure costs this triple only, and is recorded
        record["reason"] = f"{type(e).__name__}: {e}"
    if record["status"] != "written":
        for name in names:  # a triple is whole or absent
            (out / name).unlink(missing_ok=True)
    return record


def read_edits_manifest(out_dir: str | Path, problems: list[str] | None = None) -> list[dict[str, Any]]:
    """The records of ``edits.jsonl`` (a last line cut short by a kill is dropped; a bad line is said and skipped)."""
    return read_records(out_dir, EDITS_MANIFEST, problems)


@dataclass(frozen=True)
class EditSummary:
    """What a run made.

    Attributes:
        written: triples written by this run.
        failed: triples this run could not make, by reason.
        kept: triples an earlier run had already made.
        kinds: triples written by this run, by ``family/kind``.
        seconds: wall time of the run.
    """

    written: int
    failed: dict[str, int]
    kept: int
    kinds: dict[str, int] = field(default_factory=dict)
    seconds: float = 0.0


def synthesize_edits(
    n: int, out_dir: str | Path, seed: int = 0, workers: int = 2, progress: bool = True
) -> EditSummary:
    """Write triples ``0 .. n-1`` of ``seed`` into ``out_dir`` with ``edits.jsonl``; resumes an earlier run.

    Raises:
        CsgptError: ``n`` or ``seed`` is negative, or ``out_dir`` holds triples of another seed.
    """
    start = time.perf_counter()
    run = write_indexed(
        n, out_dir, seed, manifest=EDITS_MANIFEST, make=write_edit, files=lambda r: [r["before"], r["after"]],
        items="edit triples", unit="triple", desc="synth --edits", workers=workers, progress=progress, most_chunk=16,
    )  # fmt: skip
    kinds = Counter(f"{r['family']}/{r['kind']}" for r in run.records if r["status"] == "written")
    failed = Counter(r["reason"] for r in run.records if r["status"] != "written")
    return EditSummary(
        written=sum(kinds.values()),
        failed=dict(failed),
        kept=run.kept,
        kinds=dict(sorted(kinds.items())),
        seconds=time.perf_counter() - start,
    )
