"""The dataset builder: verified parts in, Parquet shards of training pairs out.

Steps: load the converted parts (their manifest and scripts); move each to the origin; drop
duplicates (see :mod:`csgpt.dataset.canonical`), keeping the first by part id; split by a hash
of the part id (stable when parts are added); for each part, build its adjacency graph, its
orderings and cuts (see :mod:`csgpt.dataset.orderings`) and write each pair as scripts; then
write the shards, a manifest and the statistics.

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
from csgpt.script.reader import Limits

__all__ = ["DatasetOptions", "DatasetSummary", "build_dataset", "load_parts", "in_test_split"]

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
    parts: int
    duplicates: int
    disconnected: int
    rows: dict[str, int]
    cell_counts: dict[int, int]


def in_test_split(part_id: str, test_percent: int) -> bool:
    """Whether a part belongs to the test split: decided by its id's hash alone."""
    return int(hashlib.sha256(part_id.encode()).hexdigest()[:8], 16) % 100 < test_percent


def load_parts(parts_dir: str | Path) -> list[tuple[str, tuple[Cell, ...]]]:
    """The converted parts of a ``csgpt convert`` folder, by part id.

    Raises:
        CsgptError: the folder has no manifest, or a part it lists is missing or unreadable.
    """
    folder = Path(parts_dir)
    from csgpt.convert.runner import read_manifest

    records = read_manifest(folder)
    if not records and not (folder / "manifest.jsonl").exists():
        raise CsgptError(f"{folder}: no manifest.jsonl; make the parts with `csgpt convert STEP... -o {folder}`")
    parts = {}
    for r in records:
        if r["status"] == "converted":
            path = folder / f"{r['part_id']}.py"
            parts[r["part_id"]] = read_script_file(path, Limits(max_cells=1000, max_surfaces=5000)).cells
    return sorted(parts.items())


def _pairs_of(part_id: str, cells: tuple[Cell, ...], options: DatasetOptions) -> dict[str, Any]:
    """Everything the shards need of one part (the per-part work, run in a worker)."""
    from csgpt.convert.verify import check_cells

    report = check_cells(cells)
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
    part_id, cells, options, path = args
    result = _pairs_of(part_id, cells, options)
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
    parts = [(pid, at_origin(cells)) for pid, cells in load_parts(parts_dir)]

    kept: dict[str, tuple[Cell, ...]] = {}
    duplicate_of: dict[str, str] = {}
    first_by_signature: dict[str, str] = {}
    for pid, cells in parts:
        sig = signature(cells)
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

    results = [json.loads(_work_path(out, pid, options).read_text()) for pid in kept]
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
        parts=len(kept),
        duplicates=len(duplicate_of),
        disconnected=sum(not r["connected"] for r in results),
        rows={k: len(v) for k, v in rows.items()},
        cell_counts=dict(sorted(cell_counts.items())),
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
