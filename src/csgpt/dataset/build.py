"""The dataset builder: verified parts in, Parquet shards of training pairs out.

Steps: load the converted parts (their manifest and scripts); move each to the origin; drop
duplicates (see :mod:`csgpt.dataset.canonical`), keeping the first by part id; split by a hash
of the part id (stable when parts are added); for each part, build its adjacency graph, its
orderings and cuts (see :mod:`csgpt.dataset.orderings`) and write each pair as scripts; then
write the shards, a manifest and the statistics.

A bad part never stops the build: a part whose file is missing or that the script reader
refuses, a manifest line that cannot be read, and a part whose cells are unbounded, empty or
overlapping (or cannot be checked) are skipped, each with its reason in ``dataset.json``.

Per-part results are kept in ``<out>/.work/``; a stopped build started again reuses them, and
the shards are assembled from them in part order, so the same inputs and seed give the same
bytes.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from csgpt.csg.cells import Cell
from csgpt.dataset.canonical import at_origin, signature
from csgpt.dataset.orderings import VARIANTS, splits
from csgpt.errors import CsgptError
from csgpt.script import read_script_file, write_pair

__all__ = ["DatasetOptions", "DatasetSummary", "Skipped", "build_dataset", "in_test_split", "load_parts"]

COLUMNS = ("part_id", "input", "output", "reuse", "input_cells", "output_cells", "variant", "ordering", "cut", "text")


@dataclass(frozen=True)
class DatasetOptions:
    """How to build pairs.

    Attributes:
        variant: the paper's augmentation: none, cut, order or cut_order.
        max_orderings: most orderings per part (order variants), drawn with the seed beyond that.
        seed: the seed of every random choice.
        test_percent: share of parts (by hash of the part id) in the test split.
        shard_rows: rows per Parquet shard.
        workers: processes for the per-part work.
    """

    variant: str = "order"
    max_orderings: int = 24
    seed: int = 0
    test_percent: int = 10
    shard_rows: int = 50_000
    workers: int = 2

    def check(self) -> None:
        problems = []
        if self.variant not in VARIANTS:
            problems.append(f"variant must be one of {', '.join(VARIANTS)}, not {self.variant!r}")
        if self.max_orderings < 1:
            problems.append("max_orderings must be at least 1")
        if not 0 <= self.test_percent <= 100:
            problems.append("test_percent must be within 0..100")
        if self.shard_rows < 1:
            problems.append("shard_rows must be at least 1")
        if problems:
            raise CsgptError("dataset options: " + "; ".join(problems))


@dataclass(frozen=True)
class DatasetSummary:
    """What a build made.

    Attributes:
        parts: parts whose pairs are in the shards.
        duplicates: parts left out as copies of another.
        disconnected: parts (among ``parts``) whose cells do not all connect.
        rows: pairs by split.
        cell_counts: parts by number of cells.
        skipped: parts and manifest lines left out as bad (``dataset.json`` has each reason).
    """

    parts: int
    duplicates: int
    disconnected: int
    rows: dict[str, int]
    cell_counts: dict[int, int]
    skipped: int = 0


@dataclass(frozen=True)
class Skipped:
    """A part (or a manifest line: ``part_id`` None) left out of the dataset, and why."""

    part_id: str | None
    reason: str


def in_test_split(part_id: str, test_percent: int) -> bool:
    """Whether a part belongs to the test split: decided by its id's hash alone."""
    return int(hashlib.sha256(part_id.encode()).hexdigest()[:8], 16) % 100 < test_percent


def load_parts(parts_dir: str | Path, skipped: list[Skipped] | None = None) -> list[tuple[str, tuple[Cell, ...]]]:
    """The converted parts of a ``csgpt convert`` folder, by part id.

    Args:
        parts_dir: the folder.
        skipped: where to record the parts and manifest lines left out, with their reasons: a
            manifest line that cannot be read, a part id that is no file name, a part file that
            is missing or that the script reader refuses (under the converter's
            :data:`~csgpt.convert.convert.PART_LIMITS`). Without it, the first such part raises.

    Raises:
        CsgptError: the folder has no manifest; without ``skipped``, a bad part.
    """
    from csgpt.convert.convert import PART_LIMITS
    from csgpt.convert.runner import MANIFEST, read_manifest

    folder = Path(parts_dir)
    if not (folder / MANIFEST).is_file():
        raise CsgptError(f"{folder}: no {MANIFEST}; make the parts with `csgpt convert STEP... -o {folder}`")
    problems: list[str] = []
    records = read_manifest(folder, problems)
    bad = [Skipped(None, p) for p in problems]
    parts = {}
    for r in records:
        if r["status"] != "converted":
            continue
        pid = r["part_id"]
        if Path(pid).name != pid or pid in ("", ".", ".."):
            bad.append(Skipped(pid, f"{folder / MANIFEST}: part id {pid!r} is not a file name"))
            continue
        try:
            parts[pid] = read_script_file(folder / f"{pid}.py", PART_LIMITS).cells
        except CsgptError as e:
            bad.append(Skipped(pid, str(e)))
    if skipped is None and bad:
        raise CsgptError(bad[0].reason)
    if skipped is not None:
        skipped.extend(bad)
    return sorted(parts.items())


def _pairs_of(part_id: str, cells: tuple[Cell, ...], options: DatasetOptions) -> dict[str, Any]:
    """Everything the shards need of one part (the per-part work, run in a worker)."""
    from csgpt.convert.verify import check_cells

    report = check_cells(cells)
    if not report.cells_valid:
        bad = [f"C{i + 1}" for i, (v, b) in enumerate(zip(report.volumes, report.bounded)) if not b or v <= 0.0]
        names = ", ".join(bad)
        raise CsgptError(
            f"cells {names} are unbounded or empty" if len(bad) > 1 else f"cell {names} is unbounded or empty"
        )
    if not report.overlap_free:
        (i, j), v = next(iter(report.overlaps.items()))
        more = f" (and {len(report.overlaps) - 1} more pairs)" if len(report.overlaps) > 1 else ""
        raise CsgptError(f"cells C{i + 1} and C{j + 1} overlap by {v:.4g} mm^3{more}")
    edges = sorted(set(report.contacts) | set(report.overlaps))
    seed = int(hashlib.sha256(f"{options.seed}:{part_id}".encode()).hexdigest()[:16], 16)
    rows, seen = [], set()
    for ordering, cut in splits(options.variant, len(cells), edges, options.max_orderings, np.random.default_rng(seed)):
        input_cells = [cells[i] for i in ordering[:cut]]
        output_cells = [cells[i] for i in ordering[cut:]]
        input_text, output_text = write_pair(input_cells, output_cells)
        if (input_text, output_text) in seen:
            continue
        seen.add((input_text, output_text))
        reuse_line = input_text.splitlines()[0]
        reuse = reuse_line.removeprefix("# reuse:").split() if reuse_line.startswith("# reuse:") else []
        rows.append(
            {
                "part_id": part_id,
                "input": input_text,
                "output": output_text,
                "reuse": reuse,
                "input_cells": cut,
                "output_cells": len(cells) - cut,
                "variant": options.variant,
                "ordering": list(ordering),
                "cut": cut,
                "text": "",
            }
        )
    return {"part_id": part_id, "cells": len(cells), "connected": report.connected, "edges": edges, "rows": rows}


def _work_path(out: Path, part_id: str, options: DatasetOptions) -> Path:
    key = json.dumps({k: v for k, v in asdict(options).items() if k in ("variant", "max_orderings", "seed")})
    digest = hashlib.sha256(key.encode()).hexdigest()[:8]
    return out / ".work" / f"{part_id}-{digest}.json"


def _write_atomic(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _do_part(args: tuple[str, tuple[Cell, ...], DatasetOptions, str]) -> str:
    """One part's pairs, or why it is skipped, written to its work file."""
    part_id, cells, options, path = args
    try:
        result = _pairs_of(part_id, cells, options)
    except CsgptError as e:  # a bad part is skipped with its reason; the build goes on
        result = {"part_id": part_id, "skipped": str(e)}
    _write_atomic(Path(path), json.dumps(result, sort_keys=True).encode())
    return part_id


def _write_shards(out: Path, split: str, rows: list[dict[str, Any]], shard_rows: int) -> list[str]:
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = pa.schema(
        [
            ("part_id", pa.string()),
            ("input", pa.string()),
            ("output", pa.string()),
            ("reuse", pa.list_(pa.string())),
            ("input_cells", pa.int32()),
            ("output_cells", pa.int32()),
            ("variant", pa.string()),
            ("ordering", pa.list_(pa.int32())),
            ("cut", pa.int32()),
            ("text", pa.string()),
        ]
    )
    count = max(1, -(-len(rows) // shard_rows))
    names = []
    for k in range(count):
        chunk = rows[k * shard_rows : (k + 1) * shard_rows]
        table = pa.Table.from_pylist(chunk, schema=schema)
        name = f"{split}-{k:05d}-of-{count:05d}.parquet"
        tmp = out / f".{name}.tmp"
        pq.write_table(table, tmp, compression="zstd")
        os.replace(tmp, out / name)
        names.append(name)
    return names


def build_dataset(
    parts_dir: str | Path, output_dir: str | Path, options: DatasetOptions = DatasetOptions(), progress: bool = True
) -> DatasetSummary:
    """Build the pairs of every converted part in ``parts_dir`` into ``output_dir``.

    Raises:
        CsgptError: bad options, or a parts folder that is missing or broken.
    """
    options.check()
    out = Path(output_dir)
    (out / ".work").mkdir(parents=True, exist_ok=True)
    skipped: list[Skipped] = []
    kept: dict[str, tuple[Cell, ...]] = {}
    duplicate_of: dict[str, str] = {}
    first_by_signature: dict[str, str] = {}
    for pid, found in load_parts(parts_dir, skipped):
        try:
            cells = at_origin(found)
            sig = signature(cells)
        except (CsgptError, ValueError, ArithmeticError) as e:  # a part the canonical form cannot take
            skipped.append(Skipped(pid, f"cannot be moved to the origin: {type(e).__name__}: {e}"))
            continue
        if sig in first_by_signature:
            duplicate_of[pid] = first_by_signature[sig]
        else:
            first_by_signature[sig] = pid
            kept[pid] = cells

    todo = [(pid, cells, options, str(_work_path(out, pid, options))) for pid, cells in kept.items()]
    todo = [t for t in todo if not Path(t[3]).exists()]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(kept), initial=len(kept) - len(todo), unit="part", desc="dataset")
    if options.workers > 1 and len(todo) > 1:
        with ProcessPoolExecutor(options.workers) as pool:
            for _ in pool.map(_do_part, todo, chunksize=4):
                if bar is not None:
                    bar.update()
    else:
        for t in todo:
            _do_part(t)
            if bar is not None:
                bar.update()
    if bar is not None:
        bar.close()

    results = []
    for pid in kept:
        result = json.loads(_work_path(out, pid, options).read_text())
        if "skipped" in result:
            skipped.append(Skipped(pid, result["skipped"]))
        else:
            results.append(result)
    rows: dict[str, list[dict[str, Any]]] = {"train": [], "test": []}
    split_of = {}
    for r in results:
        split = "test" if in_test_split(r["part_id"], options.test_percent) else "train"
        split_of[r["part_id"]] = split
        rows[split].extend(r["rows"])
    for old in out.glob("*.parquet"):
        old.unlink()
    shards = {split: _write_shards(out, split, rows[split], options.shard_rows) for split in rows if rows[split]}

    cell_counts: dict[int, int] = {}
    for r in results:
        cell_counts[r["cells"]] = cell_counts.get(r["cells"], 0) + 1
    summary = DatasetSummary(
        parts=len(results),
        duplicates=len(duplicate_of),
        disconnected=sum(not r["connected"] for r in results),
        rows={k: len(v) for k, v in rows.items()},
        cell_counts=dict(sorted(cell_counts.items())),
        skipped=len(skipped),
    )
    manifest = {
        "options": {k: v for k, v in asdict(options).items() if k != "workers"},
        "summary": asdict(summary),
        "shards": shards,
        "parts": [
            {
                "part_id": r["part_id"],
                "cells": r["cells"],
                "split": split_of[r["part_id"]],
                "pairs": len(r["rows"]),
                "connected": r["connected"],
            }
            for r in results
        ],
        "duplicates": [{"part_id": d, "duplicate_of": k} for d, k in sorted(duplicate_of.items())],
        "skipped": [asdict(s) for s in skipped],
    }
    _write_atomic(out / "dataset.json", (json.dumps(manifest, indent=1, sort_keys=True) + "\n").encode())
    from csgpt.dataset.stats import write_cell_count_figure

    write_cell_count_figure(summary.cell_counts, out / "parts_by_cells.png")
    return summary


def iter_rows(data_dir: str | Path, split: str) -> Iterable[dict[str, Any]]:
    """The rows of one split, shard by shard (for tools that need no ``datasets``)."""
    import pyarrow.parquet as pq

    for shard in sorted(Path(data_dir).glob(f"{split}-*.parquet")):
        yield from pq.read_table(shard).to_pylist()
