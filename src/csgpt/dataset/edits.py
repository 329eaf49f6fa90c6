"""Edit rows: converted edit triples (the part before, the instruction, the part after) as Parquet shards.

``csgpt synth --edits`` writes each triple's two STEP files and ``edits.jsonl``; ``csgpt convert``
turns both files into cells like any others. :func:`build_edit_rows` joins the two: for each
triple it finds both conversions in the parts folder's manifest (by the STEP file's resolved path,
or by its file name when the folder has moved), reads both parts, moves both by the before part's
bounding-box corner (so the before part starts at the origin and a cell the edit does not touch
has the same numbers in both), and writes both as canonical scripts. The cells of the before part
that the after part holds unchanged (the same half-spaces of the same surfaces, numbers to the
script's 6 decimals) are listed by name in both, so that "cells kept" can be measured later.

A triple that the generator could not make, or whose before or after part did not convert or
read back, is no row: it is listed in ``edits.json`` with its reason. The split is by a hash of
the before part's family and parameters, so no part is on both sides.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from csgpt.convert.convert import PART_LIMITS
from csgpt.convert.runner import read_jsonl, read_manifest
from csgpt.csg.aligned import bounding_box
from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import parameters
from csgpt.dataset.build import in_test_split
from csgpt.dataset.canonical import shifted
from csgpt.dataset.work import write_atomic
from csgpt.errors import CsgptError
from csgpt.script import read_script, read_script_file, write_script
from csgpt.script.edits import CHANGE_PREFIX, change_answer, edit_answer, edit_prompt, surface_changes

__all__ = [
    "EDIT_COLUMNS",
    "EditRows",
    "EditSummary",
    "build_edit_rows",
    "cell_key",
    "connected_order",
    "kept_cells",
    "training_columns",
    "write_edit_dataset",
    "write_edit_rows",
]

EDIT_COLUMNS = (
    "edit_id",
    "family",
    "kind",
    "parameter",
    "old",
    "new",
    "instruction",
    "instructions",
    "before",
    "after",
    "before_cells",
    "after_cells",
    "kept",
    "kept_as",
    "params",
    "before_part_id",
    "after_part_id",
    "input",
    "output",
    "text",
)
"""A row's columns. ``before`` and ``after`` are canonical scripts (surfaces ``S1``, ``S2``, ... in
order of first use) in one frame, the before part's corner at the origin; ``instruction`` is the
plainest phrasing and ``instructions`` every phrasing; ``old``, ``new`` and ``params`` (the before
part's parameters) are JSON; ``kept`` names the before part's cells that the after part holds
unchanged and ``kept_as`` the same cells' names in the after part, in the same order. ``input`` and
``output`` are what a model is trained on (:mod:`csgpt.script.edits`: the before part, then its
``# edit:`` line; the surfaces to change where only surfaces move, else the cells to remove, then
those to add); ``text`` is empty. In the train split
each phrasing of an instruction is a row of its own."""


@dataclass(frozen=True)
class EditRows:
    """The rows of the triples that converted, by split, and every other triple with its reason."""

    rows: dict[str, list[dict[str, Any]]]
    failed: list[dict[str, Any]]


@dataclass(frozen=True)
class EditSummary:
    """What a build made.

    Attributes:
        rows: rows by split.
        changes: of those, the rows answered by a change, by split.
        failed: triples left out, by reason (the start of each reason, before any detail).
        kinds: rows by ``family/kind``.
        kept: per ``family/kind``, the before part's cells and those kept unchanged, summed.
    """

    rows: dict[str, int]
    failed: dict[str, int]
    changes: dict[str, int] = field(default_factory=dict)
    kinds: dict[str, int] = field(default_factory=dict)
    kept: dict[str, dict[str, int]] = field(default_factory=dict)


def cell_key(cell: Cell) -> tuple[tuple[str, tuple[float, ...], int], ...]:
    """A cell by value: its half-spaces in canonical order, each surface's type and numbers and the side."""
    return tuple(
        (type(h.surface).__name__, tuple(parameters(h.surface).values()), h.sense) for h in cell.canonical().halfspaces
    )


def kept_cells(before: Sequence[Cell], after: Sequence[Cell]) -> list[tuple[int, int]]:
    """The cells of ``before`` that ``after`` holds unchanged, as ``(index in before, index in after)``.

    Cells are compared by value (:func:`cell_key`), in one frame; a cell that occurs twice is
    matched at most as often as the other part holds it.
    """
    free: dict[Any, list[int]] = {}
    for j, cell in enumerate(after):
        free.setdefault(cell_key(cell), []).append(j)
    pairs = []
    for i, cell in enumerate(before):
        places = free.get(cell_key(cell))
        if places:
            pairs.append((i, places.pop(0)))
    return pairs


def connected_order(kept: Sequence[Cell], added: Sequence[Cell]) -> list[int]:
    """An order of ``added`` in which each cell touches a kept cell or one added before it, where one exists.

    A completion is checked cell by cell, each against the cells before it; the added cells of an
    edit are written in this order so that a model learns to write them so. Cells that touch
    nothing yet go last, in their order.
    """
    from csgpt.cad.checks import check_cells

    n = len(kept)
    touching: dict[int, set[int]] = {i: set() for i in range(n + len(added))}
    for i, j in check_cells([*kept, *added]).contacts:
        touching[i].add(j)
        touching[j].add(i)
    placed = set(range(n))
    order: list[int] = []
    waiting = list(range(n, n + len(added)))
    while waiting:
        ready = next((k for k in waiting if touching[k] & placed or not placed), None)
        if ready is None:
            order.extend(k - n for k in waiting)
            break
        waiting.remove(ready)
        placed.add(ready)
        order.append(ready - n)
    return order


def training_columns(
    before: Sequence[Cell], after: Sequence[Cell], kept: Sequence[tuple[int, int]], instruction: str
) -> dict[str, str]:
    """A row's ``input``, ``output`` and ``text``: the surfaces to change, where the edit only moves surfaces;
    else remove the before cells not kept and add the after cells not kept (:mod:`csgpt.script.edits`)."""
    before_script = write_script(before)
    before_read = read_script(before_script)
    changed = surface_changes(before_read, read_script(write_script(after)))
    if changed:
        return {
            "input": edit_prompt(before_script, instruction),
            "output": change_answer(before_read, changed),
            "text": "",
        }
    kept_before, kept_after = {i for i, _ in kept}, {j for _, j in kept}
    removed = [i for i in range(len(before)) if i not in kept_before]
    added = [after[j] for j in range(len(after)) if j not in kept_after]
    remaining = [before[i] for i in sorted(kept_before)]
    ordered = [added[k] for k in connected_order(remaining, added)] if added else []
    return {
        "input": edit_prompt(before_script, instruction),
        "output": edit_answer(before, removed, ordered),
        "text": "",
    }


def by_phrasing(row: dict[str, Any]) -> list[dict[str, Any]]:
    """A row once per phrasing of its instruction, each with its own ``instruction`` and ``input``."""
    return [
        {**row, "instruction": phrasing, "input": edit_prompt(row["input"], phrasing)}
        for phrasing in row["instructions"]
    ]


def _conversions(parts_dir: Path) -> tuple[dict[str, dict[str, Any]], dict[str, list[dict[str, Any]]]]:
    """The parts manifest's records by resolved source path, and by the source's file name."""
    if not (parts_dir / "manifest.jsonl").is_file():
        raise CsgptError(
            f"{parts_dir}: no manifest.jsonl; convert the triples with `csgpt convert STEPS -o {parts_dir}`"
        )
    by_path: dict[str, dict[str, Any]] = {}
    by_name: dict[str, list[dict[str, Any]]] = {}
    for r in read_manifest(parts_dir, []):
        by_path[r["source"]] = r
        by_name.setdefault(Path(r["source"]).name, []).append(r)
    return by_path, by_name


def _part(parts_dir: Path, steps_dir: Path, name: str, conversions: Any) -> tuple[str, tuple[Cell, ...]]:
    """A triple's part (its part id and cells), or why it is not there (a :class:`CsgptError`)."""
    by_path, by_name = conversions
    record = by_path.get(str((steps_dir / name).resolve()))
    if record is None and len(by_name.get(name, [])) == 1:
        record = by_name[name][0]
    if record is None:
        raise CsgptError(f"{name} is not in {parts_dir / 'manifest.jsonl'} (not converted yet)")
    if record["status"] != "converted":
        detail = f" ({record['detail']})" if record.get("detail") else ""
        raise CsgptError(f"{name} was rejected: {record.get('reason')}{detail}")
    pid = record["part_id"]
    return pid, read_script_file(parts_dir / f"{pid}.py", PART_LIMITS).cells


def _row(triple: dict[str, Any], parts_dir: Path, steps_dir: Path, conversions: Any) -> dict[str, Any]:
    before_id, before = _part(parts_dir, steps_dir, triple["before"], conversions)
    after_id, after = _part(parts_dir, steps_dir, triple["after"], conversions)
    lo, _ = bounding_box(before)
    shift = [-x for x in lo]
    before, after = shifted(before, shift), shifted(after, shift)
    kept = kept_cells(before, after)
    if len(kept) == len(before) == len(after):
        raise CsgptError("the edited part converted to the same cells as the part before it")
    instructions = list(triple["instructions"])
    return {
        "edit_id": Path(triple["before"]).name.removesuffix("-before.step"),
        "family": triple["family"],
        "kind": triple["kind"],
        "parameter": triple["parameter"],
        "old": json.dumps(triple["old"], sort_keys=True),
        "new": json.dumps(triple["new"], sort_keys=True),
        "instruction": instructions[0],
        "instructions": instructions,
        "before": write_script(before),
        "after": write_script(after),
        "before_cells": len(before),
        "after_cells": len(after),
        "kept": [f"C{i + 1}" for i, _ in kept],
        "kept_as": [f"C{j + 1}" for _, j in kept],
        "params": json.dumps(triple["params"], sort_keys=True),
        "before_part_id": before_id,
        "after_part_id": after_id,
        **training_columns(before, after, kept, instructions[0]),
    }


def build_edit_rows(parts_dir: str | Path, edits_manifest: str | Path, test_percent: int = 10) -> EditRows:
    """The edit rows of every triple in ``edits_manifest`` whose two parts ``parts_dir`` holds converted.

    Args:
        parts_dir: the folder ``csgpt convert`` wrote the triples' parts to.
        edits_manifest: ``edits.jsonl`` of ``csgpt synth --edits`` (its folder holds the STEP files).
        test_percent: share of before parts (by family and parameters) in the test split.

    Raises:
        CsgptError: either file is missing.
    """
    manifest, parts = Path(edits_manifest), Path(parts_dir)
    if not manifest.is_file():
        raise CsgptError(f"{manifest}: no such file; write the triples with `csgpt synth --edits -n N -o DIR`")
    conversions = _conversions(parts)
    problems: list[str] = []
    triples = read_jsonl(manifest, problems, ("before", "after", "status"))
    rows: dict[str, list[dict[str, Any]]] = {"train": [], "test": []}
    failed: list[dict[str, Any]] = [{"edit_id": None, "reason": p} for p in problems]
    for t in sorted(triples, key=lambda t: t.get("index", 0)):
        edit_id = Path(t["before"]).name.removesuffix("-before.step")
        if t["status"] != "written":
            failed.append({"edit_id": edit_id, "reason": f"not made: {t.get('reason')}"})
            continue
        try:
            row = _row(t, parts, manifest.parent, conversions)
        except CsgptError as e:
            failed.append({"edit_id": edit_id, "reason": str(e)})
            continue
        key = t["family"] + ":" + json.dumps(t["params"], sort_keys=True)
        rows["test" if in_test_split(key, test_percent) else "train"].append(row)
    return EditRows(rows, failed)


def _schema() -> Any:
    import pyarrow as pa

    lists = ("instructions", "kept", "kept_as")
    ints = ("before_cells", "after_cells")
    return pa.schema(
        [(c, pa.list_(pa.string()) if c in lists else pa.int32() if c in ints else pa.string()) for c in EDIT_COLUMNS]
    )


def _reason_kind(reason: str) -> str:
    """A reason without the file names and details: what the summary counts."""
    if reason.startswith("not made"):
        return "not made"
    for kind in (
        "was rejected",
        "not converted yet",
        "same cells",
        "nothing to remove",
        "no hole or pin",
        "more cells than",
    ):
        if kind in reason:
            return kind
    return "unreadable"


def write_edit_dataset(
    parts_dir: str | Path, edits_manifest: str | Path, output_dir: str | Path, test_percent: int = 10
) -> EditSummary:
    """Write the edit rows as ``train-*.parquet`` and ``test-*.parquet`` with ``edits.json`` (counts, every
    triple left out and why, cells kept by edit kind) into ``output_dir``.

    Raises:
        CsgptError: a file is missing (see :func:`build_edit_rows`).
    """
    built = build_edit_rows(parts_dir, edits_manifest, test_percent)
    about = {"parts": str(parts_dir), "edits": str(edits_manifest), "test_percent": test_percent}
    return write_edit_rows(built, output_dir, about)


def write_edit_rows(built: EditRows, output_dir: str | Path, about: dict[str, Any], name: str = "edits") -> EditSummary:
    """Write edit rows as ``train-<name>.parquet`` and ``test-<name>.parquet`` with ``<name>.json`` (``about``,
    the counts, what was left out and why, cells kept by edit kind) into ``output_dir``.

    Only this name's files are replaced, so the triples' rows (``edits``) and the removals' rows
    (``removals``) can share one folder, which trains as one dataset.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    for old in out.glob(f"*-{name}.parquet"):
        old.unlink()
    shards = {}
    for split, edits in built.rows.items():
        rows = [r for row in edits for r in by_phrasing(row)] if split == "train" else edits
        if rows:
            shard = f"{split}-{name}.parquet"
            pq.write_table(pa.Table.from_pylist(rows, schema=_schema()), out / shard, compression="zstd")
            shards[split] = [shard]
    kinds: Counter[str] = Counter()
    kept: dict[str, dict[str, int]] = {}
    for row in (r for rows in built.rows.values() for r in rows):
        kind = f"{row['family']}/{row['kind']}"
        kinds[kind] += 1
        entry = kept.setdefault(kind, {"before_cells": 0, "kept": 0, "triples_keeping_some": 0})
        entry["before_cells"] += row["before_cells"]
        entry["kept"] += len(row["kept"])
        entry["triples_keeping_some"] += bool(row["kept"])
    summary = EditSummary(
        rows={k: len(v) for k, v in built.rows.items()},
        changes={k: sum(r["output"].startswith(CHANGE_PREFIX) for r in v) for k, v in built.rows.items()},
        failed=dict(sorted(Counter(_reason_kind(f["reason"]) for f in built.failed).items())),
        kinds=dict(sorted(kinds.items())),
        kept=dict(sorted(kept.items())),
    )
    record = {**about, "summary": asdict(summary), "shards": shards, "failed": built.failed}
    write_atomic(out / f"{name}.json", (json.dumps(record, indent=1, sort_keys=True) + "\n").encode())
    return summary
