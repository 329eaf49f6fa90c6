"""Converting many STEP files: worker processes with a time limit, a manifest, and resume.

Each file is converted by :func:`csgpt.convert.convert.convert_one` in a worker process, so a
crash or a hang inside FreeCAD costs that file only: a worker that overruns the time limit is
killed and replaced, and the file is recorded as a time-out. Every result is appended to
``manifest.jsonl`` in the output folder as soon as it is known; a run that is stopped and
started again skips the files the manifest already holds, so nothing is lost or done twice.
Files are known by their resolved path, so ``./a.step``, ``b/../a.step`` and a link to it are
one file, converted once. A line of the manifest that cannot be read is skipped, and said so,
and every record after it is kept.
``executor="ray"`` runs the same function as Ray tasks instead, for clusters.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import time
import warnings
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import Any, cast

from csgpt.convert.convert import ConversionRecord, ConvertOptions, Reason, convert_one, part_id

__all__ = ["ConvertSummary", "convert_all", "read_jsonl", "read_manifest", "step_files"]

MANIFEST = "manifest.jsonl"


RECORD_KEYS = ("source", "part_id", "status")
"""What every manifest record holds; a line without them is not a record."""


def step_files(inputs: Iterable[str | Path]) -> list[Path]:
    """The STEP files named, and those in the folders named, by resolved path, without repeats.

    A file named twice, by another spelling (``./a.step``, ``b/../a.step``) or through a link,
    comes once, at its first place.
    """
    found: dict[Path, None] = {}
    for item in inputs:
        p = Path(item)
        if p.is_dir():
            for f in sorted(p.rglob("*")):
                if f.suffix.lower() in (".step", ".stp") and f.is_file():
                    found.setdefault(f.resolve(), None)
        else:
            found.setdefault(p.resolve(), None)
    return list(found)


def read_manifest(output_dir: str | Path, problems: list[str] | None = None) -> list[dict[str, Any]]:
    """The manifest's records (see :func:`read_jsonl`; a line without a source, part id and status
    is no record and is skipped the same way)."""
    return read_jsonl(Path(output_dir) / MANIFEST, problems, RECORD_KEYS)


def read_jsonl(path: Path, problems: list[str] | None = None, required: tuple[str, ...] = ()) -> list[dict[str, Any]]:
    """The records of an append-only JSON-lines file.

    A last line cut short by a kill (no line end, not JSON) is dropped and cut from the file, so
    the next record appended starts a line of its own. Any other line that is not a JSON object
    with the ``required`` keys is skipped and left in the file, and the records after it are kept.
    Each dropped or skipped line is said: appended to ``problems`` when given, else a warning.
    """
    if not path.exists():
        return []
    said: list[str] = [] if problems is None else problems
    before = len(said)
    records: list[dict[str, Any]] = []
    last = b""  # a last line without its line end
    with path.open("rb") as f:
        for number, line in enumerate(f, start=1):
            if not line.endswith(b"\n"):
                last = line
                break
            record = _record(line, required)
            if record is None:
                said.append(f"{path}:{number}: {_what(line, required)}; line skipped")
            else:
                records.append(record)
    if last:
        record = _record(last, required)
        with path.open("r+b") as f:
            if record is not None:
                records.append(record)
                f.seek(0, 2)
                f.write(b"\n")  # complete the line, or the next record appended would join it
            else:
                f.truncate(path.stat().st_size - len(last))
                said.append(f"{path}:{number}: a last line cut short (a stopped run); dropped")
    if problems is None:
        for note in said[before:]:
            warnings.warn(note, stacklevel=2)
    return records


def _record(line: bytes, required: tuple[str, ...]) -> dict[str, Any] | None:
    try:
        record = json.loads(line)
    except ValueError:
        return None
    if not isinstance(record, dict) or any(not isinstance(record.get(k), str) for k in required):
        return None
    return record


def _what(line: bytes, required: tuple[str, ...]) -> str:
    if not line.strip():
        return "an empty line"
    try:
        json.loads(line)
    except ValueError:
        return "not JSON"
    return "not a record with " + ", ".join(required) if required else "not a JSON object"


@dataclass(frozen=True)
class ConvertSummary:
    """What a run did.

    Attributes:
        converted: files converted by this run.
        rejected: files rejected by this run, by reason.
        skipped: files an earlier run has in the manifest already.
        seconds: the run's time.
        geouned_seconds: the time GEOUNED took, summed over files.
        problems: lines of the manifest that were skipped or dropped, each with its place.
    """

    converted: int
    rejected: dict[str, int]
    skipped: int
    seconds: float
    geouned_seconds: float
    problems: tuple[str, ...] = field(default_factory=tuple)


def _worker(conn: Connection, output_dir: str, options: ConvertOptions) -> None:
    while True:
        try:
            source = conn.recv()
        except EOFError:
            return
        conn.send(convert_one(source, output_dir, options).to_json())


class _Pool:
    """Worker processes fed one file at a time, killed and replaced when a file overruns."""

    def __init__(self, workers: int, output_dir: Path, options: ConvertOptions) -> None:
        self.context = mp.get_context("spawn")
        self.output_dir, self.options = output_dir, options
        self.slots: list[tuple[Any, Connection] | None] = [None] * workers

    def _start(self, i: int) -> tuple[Any, Connection]:
        parent, child = self.context.Pipe()
        process = self.context.Process(target=_worker, args=(child, str(self.output_dir), self.options), daemon=True)
        process.start()
        child.close()
        self.slots[i] = (process, parent)
        return process, parent

    def run(self, sources: list[Path]) -> Iterator[dict[str, Any]]:
        queue = list(reversed(sources))
        busy: dict[int, tuple[Path, float]] = {}
        while queue or busy:
            for i in range(len(self.slots)):
                if i not in busy and queue:
                    _, conn = self.slots[i] or self._start(i)
                    source = queue.pop()
                    conn.send(str(source))
                    busy[i] = (source, time.monotonic())
            conns = {slot[1]: i for i in busy if (slot := self.slots[i]) is not None}  # every busy slot has one
            deadline = min(start for _, start in busy.values()) + self.options.time_limit
            # wait() returns some of the objects it is given: here connections.
            ready = cast("list[Connection]", wait(list(conns), timeout=max(0.0, deadline - time.monotonic())))
            for conn in ready:
                i = conns[conn]
                source, start = busy.pop(i)
                try:
                    yield conn.recv()
                except (EOFError, OSError):
                    yield self._failed(i, source, "crash", "the worker process died", start)
            now = time.monotonic()
            for i, (source, start) in list(busy.items()):
                if now - start >= self.options.time_limit:
                    del busy[i]
                    yield self._failed(i, source, "timeout", f"over {self.options.time_limit:g} s", start)

    def _failed(self, i: int, source: Path, reason: Reason, detail: str, start: float) -> dict[str, Any]:
        process, conn = self.slots[i]  # type: ignore[misc]
        process.kill()
        process.join()
        conn.close()
        self.slots[i] = None
        record = ConversionRecord(str(source), part_id(source), "rejected", reason, detail)
        record.seconds = time.monotonic() - start
        return record.to_json()

    def close(self) -> None:
        for slot in self.slots:
            if slot is not None:
                slot[1].close()
                slot[0].join(timeout=5)
                if slot[0].is_alive():
                    slot[0].kill()


def _ray_run(sources: list[Path], output_dir: Path, options: ConvertOptions) -> Iterator[dict[str, Any]]:
    import ray

    if not ray.is_initialized():
        ray.init(include_dashboard=False, log_to_driver=False)
    # The signature spelled out: ray's overloads take convert_one (options has a default) for a two-argument one.
    one: Callable[[str, str, ConvertOptions], ConversionRecord] = convert_one
    task = ray.remote(max_retries=0)(one)
    pending = {task.remote(str(s), str(output_dir), options): (s, time.monotonic()) for s in sources}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
        for ref in done:
            source, start = pending.pop(ref)
            try:
                yield ray.get(ref).to_json()
            except Exception as e:  # a worker that died: Ray raises its own error types
                record = ConversionRecord(str(source), part_id(source), "rejected", "crash", f"{type(e).__name__}")
                yield record.to_json()
        now = time.monotonic()
        for ref, (source, start) in list(pending.items()):
            if now - start > options.time_limit:
                ray.cancel(ref, force=True)
                del pending[ref]
                record = ConversionRecord(
                    str(source), part_id(source), "rejected", "timeout", f"over {options.time_limit:g} s"
                )
                yield record.to_json()


def convert_all(
    inputs: Iterable[str | Path],
    output_dir: str | Path,
    options: ConvertOptions = ConvertOptions(),
    workers: int = 2,
    executor: str = "local",
    progress: bool = True,
) -> ConvertSummary:
    """Convert every STEP file named or found in the folders named; resumes an earlier run."""
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    problems: list[str] = []
    done = {str(Path(r["source"]).resolve()) for r in read_manifest(out, problems)}
    sources = [s for s in step_files(inputs) if str(s) not in done]
    start = time.perf_counter()
    runner = _ray_run(sources, out, options) if executor == "ray" else None
    pool = None
    if runner is None:
        pool = _Pool(max(1, workers), out, options)
        runner = pool.run(sources)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(sources), unit="part", desc="convert", smoothing=0.1)
    converted, geouned = 0, 0.0
    rejected: dict[str, int] = {}
    try:
        with (out / MANIFEST).open("a", encoding="utf-8") as manifest:
            for record in runner:
                manifest.write(json.dumps(record, sort_keys=True) + "\n")
                manifest.flush()
                geouned += record.get("geouned_seconds", 0.0)
                if record["status"] == "converted":
                    converted += 1
                else:
                    rejected[record["reason"]] = rejected.get(record["reason"], 0) + 1
                if bar is not None:
                    bar.update()
                    bar.set_postfix(ok=converted, rejected=sum(rejected.values()))
    finally:
        if bar is not None:
            bar.close()
        if pool is not None:
            pool.close()
    return ConvertSummary(converted, rejected, len(done), time.perf_counter() - start, geouned, tuple(problems))
