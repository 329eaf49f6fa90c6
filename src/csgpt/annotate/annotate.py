"""Filling the ``text`` column of a dataset folder, shard by shard.

Each shard is read, the rows that have no text yet (every row with ``overwrite``) get a note on
their output from the annotator, and the shard is written again under the same name, with the
same schema, atomically: a reader sees the old shard or the new one, never half of one. A row
whose note cannot be had keeps the text it had (none, or the old one with ``overwrite``) and is
counted as failed with its reason; nothing is ever made up for it.

With ``phrasings="train"`` the describer's note on each row of the train split is written in one
of several training phrasings (:mod:`csgpt.annotate.phrasings`), chosen per row; the other splits
keep the describer's own note, which evaluation judges text following against.

A run that stops (Ctrl-C, or an endpoint that refuses or is down) first writes the shard it was
working on with the notes it has; the VLM's answers are also kept in a cache as they come. A
run started again skips rows that have text, and takes from the cache what was asked before.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Generator
from concurrent.futures import Future, ProcessPoolExecutor, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any, Literal

from csgpt.annotate.describe import Note, describe_cells
from csgpt.annotate.phrasings import Phrasings, phrase, row_seed
from csgpt.annotate.vlm import Cache, EndpointError, VlmClient, VlmOptions
from csgpt.errors import CsgptError
from csgpt.render.png import encode_png
from csgpt.render.views import RenderOptions, render
from csgpt.script import read_completion, read_script

__all__ = [
    "ANNOTATORS",
    "ANNOTATE_PHRASINGS",
    "AnnotateOptions",
    "AnnotateReport",
    "annotate_dataset",
    "annotate_row",
    "describe_row",
]

ANNOTATORS = ("describe", "vlm")

ANNOTATE_PHRASINGS: tuple[Literal["describer", "train"], ...] = ("describer", "train")
"""What ``describe`` writes on the train split: the describer's own note, or a training phrasing of it."""

MAX_LISTED_FAILURES = 20
"""Failures the report lists one by one (all are counted)."""


@dataclass(frozen=True)
class AnnotateOptions:
    """What to annotate, and with what.

    Attributes:
        annotator: ``describe`` (offline, from the cells) or ``vlm`` (the paper's prompt and renders).
        splits: which splits' shards to annotate.
        overwrite: annotate rows that already have text too (a failure keeps the old text).
        limit: annotate at most this many rows this run (``None``: all).
        workers: processes for ``describe``; ``vlm`` runs :attr:`VlmOptions.workers` threads.
        cache_dir: where the VLM's answers are kept (default: ``DATA/.annotate-cache``).
        render: how the pictures for the VLM are drawn.
        vlm: the endpoint, model and retries.
        phrasings: ``describer`` (the note as the describer writes it) or ``train`` (the train
            split's notes in training phrasings, one per row; other splits keep the describer's).
    """

    annotator: str = "describe"
    splits: tuple[str, ...] = ("train", "test")
    overwrite: bool = False
    limit: int | None = None
    workers: int = 1
    cache_dir: str | None = None
    render: RenderOptions = RenderOptions()
    vlm: VlmOptions = VlmOptions()
    phrasings: Literal["describer", "train"] = "describer"

    def check(self) -> None:
        problems = []
        if self.annotator not in ANNOTATORS:
            problems.append(f"annotator must be one of {', '.join(ANNOTATORS)}, not {self.annotator!r}")
        if not self.splits:
            problems.append("name at least one split")
        if self.limit is not None and self.limit < 0:
            problems.append("limit must not be negative")
        if self.workers < 1:
            problems.append("workers must be at least 1")
        if self.phrasings not in ANNOTATE_PHRASINGS:
            problems.append(f"phrasings must be one of {', '.join(ANNOTATE_PHRASINGS)}, not {self.phrasings!r}")
        elif self.phrasings != "describer" and self.annotator != "describe":
            problems.append("phrasings rewrite the describer's notes: use them with --annotator describe")
        if problems:
            raise CsgptError("annotate options: " + "; ".join(problems))
        self.render.check()
        if self.annotator == "vlm":
            self.vlm.check()


@dataclass
class AnnotateReport:
    """What a run did.

    Attributes:
        annotated: rows that got a note this run.
        cached: of those, notes taken from the cache (no request made).
        failed: rows whose note could not be had (they keep their old text, or none).
        skipped: rows left alone because they had text already.
        shards: shards written again.
        failures: ``(shard:row part_id, reason)`` for the first :data:`MAX_LISTED_FAILURES` failures.
        stopped: why the run stopped before the end, if it did.
        seconds: how long it took.
    """

    annotated: int = 0
    cached: int = 0
    failed: int = 0
    skipped: int = 0
    shards: int = 0
    failures: list[tuple[str, str]] = field(default_factory=list)
    stopped: str | None = None
    seconds: float = 0.0


@dataclass(frozen=True)
class _Result:
    text: str | None
    cached: bool = False
    error: str | None = None


def _cells(row: dict[str, Any]) -> tuple[Any, Any]:
    where = f"{row.get('part_id', '?')}"
    script = read_script(row["input"], source=f"{where} input")
    completion = read_completion(row["output"], script, source=f"{where} output")
    return script.cells, completion.cells


def describe_row(row: dict[str, Any]) -> Note:
    """The describer's note on one row's output (its ``input`` and ``output`` scripts).

    Raises:
        CsgptError: a script is unreadable, or its output cannot be described.
    """
    return describe_cells(*_cells(row))


def annotate_row(row: dict[str, Any], phrasings: Phrasings = "describer") -> str:
    """The offline note on one row's output, in the describer's words or in the row's phrasing.

    Args:
        row: a dataset row (``input``, ``output``; ``part_id`` names it in errors).
        phrasings: ``describer``, ``train`` or ``heldout`` (:mod:`csgpt.annotate.phrasings`),
            the choices drawn with the row's seed, so the same row always reads the same.

    Raises:
        CsgptError: a script is unreadable, or its output cannot be described.
    """
    return phrase(describe_row(row), phrasings, row_seed(row))


def _failure(e: Exception) -> _Result:
    """A row's failure; an error that is not csgpt's own is a bug, named by its type."""
    return _Result(None, error=str(e) if isinstance(e, CsgptError) else f"internal error {type(e).__name__}: {e}")


def _describe(row: dict[str, Any], phrasings: Phrasings = "describer") -> _Result:
    try:
        return _Result(annotate_row(row, phrasings))
    except Exception as e:  # one odd row must not end a run over a whole dataset
        return _failure(e)


class _Vlm:
    def __init__(self, options: AnnotateOptions, cache: Cache) -> None:
        self.options = options
        self.cache = cache
        self.client = VlmClient(options.vlm)

    def __call__(self, row: dict[str, Any]) -> _Result:
        try:
            input_cells, output_cells = _cells(row)
            image = encode_png(render(input_cells, output_cells, self.options.render))
        except Exception as e:  # one odd row must not end a run over a whole dataset
            return _failure(e)
        key = Cache.key(self.options.vlm.model, self.options.vlm.prompt, image)
        text = self.cache.get(key)
        if text is not None:
            return _Result(text, cached=True)
        try:
            text = self.client.describe(image)
        except EndpointError:
            raise
        except CsgptError as e:
            return _Result(None, error=str(e))
        self.cache.put(key, text, self.options.vlm.model)
        return _Result(text)


def _shards(folder: Path, splits: tuple[str, ...]) -> list[tuple[str, Path]]:
    """``(split, shard)`` for each shard of the splits."""
    shards = [(split, s) for split in splits for s in sorted(folder.glob(f"{split}-*.parquet"))]
    if not shards:
        raise CsgptError(
            f"{folder}: no {'/'.join(splits)} shards (*.parquet); "
            f"make the dataset with `csgpt dataset PARTS -o {folder}`"
        )
    return shards


def _write_atomic(table: Any, path: Path) -> None:
    import pyarrow.parquet as pq

    tmp = path.with_name(f".{path.name}.tmp")
    pq.write_table(table, tmp, compression="zstd")
    os.replace(tmp, path)


def _results(
    work: Callable[[dict[str, Any]], _Result], rows: list[dict[str, Any]], options: AnnotateOptions
) -> Generator[tuple[int, _Result], None, None]:
    """``(index, result)`` for the rows, as they finish; closing it drops the rows not begun."""
    if options.annotator == "describe":
        if options.workers == 1 or len(rows) < 2:
            for i, row in enumerate(rows):
                yield i, work(row)
            return
        processes = ProcessPoolExecutor(options.workers)
        try:
            yield from enumerate(processes.map(work, rows, chunksize=32))
        finally:
            processes.shutdown(wait=True, cancel_futures=True)
        return
    pool = ThreadPoolExecutor(options.vlm.workers)
    futures: dict[Future[_Result], int] = {pool.submit(work, row): i for i, row in enumerate(rows)}
    try:
        pending = set(futures)
        while pending:
            done, pending = wait(pending, return_when="FIRST_COMPLETED")
            finished = sorted(done, key=futures.__getitem__)
            for future in finished:  # every note had first, then the first error (a stop)
                if future.exception() is None:
                    yield futures[future], future.result()
            for future in finished:
                error = future.exception()
                if error is not None:
                    raise error
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _annotate_shard(
    shard: Path,
    todo: list[int],
    work: Callable[[dict[str, Any]], _Result],
    options: AnnotateOptions,
    report: AnnotateReport,
    bar: Any,
) -> None:
    """Annotate rows ``todo`` of one shard and write it again; on a stop, with the notes it has."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pq.read_table(shard)
    texts = table.column("text").to_pylist()
    rows = table.select(["part_id", "input", "output"]).take(todo).to_pylist()
    changed = False
    results = _results(work, rows, options)
    try:
        for k, result in results:
            if result.text is not None:
                texts[todo[k]] = result.text
                report.annotated += 1
                report.cached += result.cached
                changed = True
            else:
                report.failed += 1
                if len(report.failures) < MAX_LISTED_FAILURES:
                    report.failures.append((f"{shard.name}:{todo[k]} {rows[k]['part_id']}", result.error or "unknown"))
            if bar is not None:
                bar.update()
                bar.set_postfix(failed=report.failed, cached=report.cached, refresh=False)
    except EndpointError as e:
        report.stopped = str(e)
    finally:  # a stop (Ctrl-C too) drops the rows not begun and keeps the notes already had
        results.close()
        if changed:
            column = table.schema.get_field_index("text")
            field_ = table.schema.field(column)
            _write_atomic(table.set_column(column, field_, pa.array(texts, type=field_.type)), shard)
            report.shards += 1


def annotate_dataset(
    data_dir: str | Path, options: AnnotateOptions = AnnotateOptions(), progress: bool = True
) -> AnnotateReport:
    """Fill the ``text`` column of the shards in ``data_dir`` (see the module's notes).

    Raises:
        CsgptError: bad options, or no shards in the folder. Failures of single rows, and an
            endpoint that stops the run, are in the report instead.
    """
    import pyarrow.parquet as pq

    options.check()
    start = time.perf_counter()
    folder = Path(data_dir)
    shards = _shards(folder, options.splits)
    report = AnnotateReport()
    plans = []
    for split, shard in shards:
        texts = pq.read_table(shard, columns=["text"]).column("text").to_pylist()
        todo = [i for i, t in enumerate(texts) if options.overwrite or not t]
        report.skipped += len(texts) - len(todo)
        plans.append((split, shard, todo))
    budget = sum(len(t) for *_, t in plans) if options.limit is None else options.limit
    total = min(budget, sum(len(t) for *_, t in plans))

    vlm = _Vlm(options, Cache(options.cache_dir or folder / ".annotate-cache")) if options.annotator == "vlm" else None
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=total, unit="row", desc=f"annotate ({options.annotator})")

    try:
        for split, shard, todo in plans:
            if budget <= 0 or report.stopped:
                break
            todo = todo[:budget]
            budget -= len(todo)
            work: Callable[[dict[str, Any]], _Result]
            if vlm is not None:
                work = vlm
            else:
                work = partial(_describe, phrasings=options.phrasings if split == "train" else "describer")
            if todo:
                _annotate_shard(shard, todo, work, options, report, bar)
    finally:
        if bar is not None:
            bar.close()
        report.seconds = time.perf_counter() - start
    return report
