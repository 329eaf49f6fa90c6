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

import json
import math
import multiprocessing as mp
import time
from collections import Counter
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from csgpt.errors import CsgptError
from csgpt.synth.edits import Edit, draw_edit
from csgpt.synth.families import check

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
    from csgpt.convert.runner import read_jsonl

    return read_jsonl(Path(out_dir) / EDITS_MANIFEST, problems)


def _write_manifest(out: Path, records: list[dict[str, Any]]) -> None:
    text = "".join(json.dumps(r, sort_keys=True) + "\n" for r in sorted(records, key=lambda r: r["index"]))
    tmp = out / (EDITS_MANIFEST + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(out / EDITS_MANIFEST)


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


def _files_there(out: Path, record: dict[str, Any]) -> bool:
    return all((out / record[k]).is_file() for k in ("before", "after"))


def _work(args: tuple[int, int, str]) -> dict[str, Any]:
    return write_edit(*args)


def _records(todo: list[tuple[int, int, str]], workers: int) -> Iterator[dict[str, Any]]:
    if workers <= 1 or len(todo) <= 1:
        yield from map(_work, todo)
        return
    chunk = max(1, min(16, math.ceil(len(todo) / (workers * 8))))
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
        yield from pool.map(_work, todo, chunksize=chunk)


def synthesize_edits(
    n: int, out_dir: str | Path, seed: int = 0, workers: int = 2, progress: bool = True
) -> EditSummary:
    """Write triples ``0 .. n-1`` of ``seed`` into ``out_dir`` with ``edits.jsonl``; resumes an earlier run.

    Raises:
        CsgptError: ``n`` or ``seed`` is negative, or ``out_dir`` holds triples of another seed.
    """
    if n < 0 or seed < 0:
        raise CsgptError(f"the number of triples and the seed must be at least 0, not n={n}, seed={seed}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    records = read_edits_manifest(out)
    for r in records:
        if r.get("seed") != seed:
            raise CsgptError(f"{out} holds edit triples of seed {r.get('seed')}, not {seed}: choose another folder")
    whole = {r["index"]: r for r in records if r["status"] != "written" or _files_there(out, r)}
    if len(whole) != len(records):  # files deleted since: forget those triples, and make them again
        _write_manifest(out, list(whole.values()))
    todo = [(seed, i, str(out)) for i in range(n) if i not in whole]
    reorder = bool(whole) and bool(todo) and todo[0][1] < max(whole)
    start = time.perf_counter()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, initial=n - len(todo), unit="triple", desc="synth --edits", smoothing=0.1)
    failed: Counter[str] = Counter()
    kinds: Counter[str] = Counter()
    try:
        with (out / EDITS_MANIFEST).open("a", encoding="utf-8") as manifest:
            for record in _records(todo, workers):
                manifest.write(json.dumps(record, sort_keys=True) + "\n")
                manifest.flush()
                if record["status"] == "written":
                    kinds[f"{record['family']}/{record['kind']}"] += 1
                else:
                    failed[record["reason"]] += 1
                if bar is not None:
                    bar.update()
    finally:
        if bar is not None:
            bar.close()
    if reorder:
        _write_manifest(out, read_edits_manifest(out))
    return EditSummary(
        written=sum(kinds.values()),
        failed=dict(failed),
        kept=len(whole),
        kinds=dict(sorted(kinds.items())),
        seconds=time.perf_counter() - start,
    )
