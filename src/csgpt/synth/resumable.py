"""Writing items ``0 .. n-1`` of a seed into a folder with a JSON-lines manifest, resumably.

``csgpt synth`` (parts) and ``csgpt synth --edits`` (edit triples) both write numbered items,
each made by a top-level function ``make(seed, index, out_dir) -> record``. Every item gets one
manifest line: ``status`` ``written`` (its files named in ``files(record)``) or else its
``reason``. A stopped run started again keeps the items its manifest holds whose files are still
there, makes the rest, and sorts the manifest when it filled gaps, so the same ``n`` and seed
give the same manifest.
"""

from __future__ import annotations

import json
import math
import multiprocessing as mp
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from csgpt.errors import CsgptError

__all__ = ["Resumed", "read_records", "write_indexed", "write_records"]

Record = dict[str, Any]
Make = Callable[[int, int, str], Record]


def read_records(out_dir: str | Path, name: str, problems: list[str] | None = None) -> list[Record]:
    """The manifest's records; a last line cut short by a kill is dropped (a bad line is said and skipped)."""
    from csgpt.convert.runner import read_jsonl

    return read_jsonl(Path(out_dir) / name, problems)


def write_records(out: Path, name: str, records: list[Record]) -> None:
    """Replace the manifest with these records in index order, atomically."""
    text = "".join(json.dumps(r, sort_keys=True) + "\n" for r in sorted(records, key=lambda r: r["index"]))
    tmp = out / (name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(out / name)


@dataclass(frozen=True)
class Resumed:
    """What a run made: the records it wrote, and how many an earlier run had made already."""

    records: list[Record]
    kept: int


def _call(args: tuple[Make, int, int, str]) -> Record:
    make, seed, index, out = args
    return make(seed, index, out)


def _made(todo: list[tuple[Make, int, int, str]], workers: int, most_chunk: int) -> Iterator[Record]:
    if workers <= 1 or len(todo) <= 1:
        yield from map(_call, todo)
        return
    chunk = max(1, min(most_chunk, math.ceil(len(todo) / (workers * 8))))
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
        yield from pool.map(_call, todo, chunksize=chunk)


def write_indexed(
    n: int,
    out_dir: str | Path,
    seed: int,
    *,
    manifest: str,
    make: Make,
    files: Callable[[Record], list[str]],
    items: str,
    unit: str,
    desc: str,
    workers: int = 2,
    progress: bool = True,
    most_chunk: int = 32,
) -> Resumed:
    """Make items ``0 .. n-1`` of ``seed`` in ``out_dir`` that its manifest does not already hold.

    Args:
        manifest: the manifest's file name in ``out_dir``.
        make: a top-level function (worker processes import it) making one item's files and record.
        files: the file names a written record stands for.
        items: what the items are called in messages ("parts", "edit triples").
        unit, desc: the progress bar's unit ("part") and label ("synth").

    Raises:
        CsgptError: ``n`` or ``seed`` is negative, or ``out_dir`` holds items of another seed.
    """
    if n < 0 or seed < 0:
        raise CsgptError(f"the number of {items} and the seed must be at least 0, not n={n}, seed={seed}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    records = read_records(out, manifest)
    for r in records:
        if r.get("seed") != seed:
            raise CsgptError(f"{out} holds {items} of seed {r.get('seed')}, not {seed}: choose another folder")
    done = {
        r["index"]: r for r in records if r["status"] != "written" or all((out / name).is_file() for name in files(r))
    }
    if len(done) != len(records):  # files deleted since: forget those items, and make them again
        write_records(out, manifest, list(done.values()))
    todo = [(make, seed, i, str(out)) for i in range(n) if i not in done]
    reorder = bool(done) and bool(todo) and todo[0][2] < max(done)  # gaps filled: sort the manifest after
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, initial=n - len(todo), unit=unit, desc=desc, smoothing=0.1)
    made: list[Record] = []
    try:
        with (out / manifest).open("a", encoding="utf-8") as f:
            for record in _made(todo, workers, most_chunk):
                f.write(json.dumps(record, sort_keys=True) + "\n")
                f.flush()
                made.append(record)
                if bar is not None:
                    bar.update()
    finally:
        if bar is not None:
            bar.close()
    if reorder:
        write_records(out, manifest, read_records(out, manifest))
    return Resumed(made, len(done))
