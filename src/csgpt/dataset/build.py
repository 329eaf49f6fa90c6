"""The dataset builder: verified parts in, Parquet shards of training pairs out.

Steps (:func:`build_dataset` reads them top to bottom):

1. load each source's converted parts (its manifest and scripts) and move each part to the origin;
2. with ``subparts`` on, replace each part of more than ``subpart_max_cells`` cells by connected sets
   of its cells drawn with the seed (see :mod:`csgpt.dataset.subparts`), each moved to the origin;
3. drop duplicates over every source (see :mod:`csgpt.dataset.canonical`), keeping the first in
   source order, then by part id and sub-part;
4. split by a hash of the source part's id (stable when parts are added; every sub-part of a part
   goes where the part goes);
5. for each part and sub-part, build its adjacency graph, its orderings and cuts (see
   :mod:`csgpt.dataset.orderings`) and write each pair as scripts;
6. write the shards, the train pairs of each source as often as its weight says (see
   :mod:`csgpt.dataset.sources`), ``dataset.json`` and the figures.

A bad part never stops the build: a part whose file is missing or that the script reader
refuses, a manifest line that cannot be read, and a part whose cells are unbounded, empty or
overlapping (or cannot be checked) are skipped, each with its reason in ``dataset.json``.

Per-part results (a large part's contact graph and sub-parts, each unit's pairs) are kept in
``<out>/.work/``; a stopped build started again reuses them, and the shards are assembled from
them in unit order, so the same inputs and seed give the same bytes.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from csgpt.cad.checks import check_cells
from csgpt.convert.convert import PART_LIMITS
from csgpt.convert.runner import MANIFEST, read_manifest
from csgpt.csg.cells import Cell
from csgpt.dataset.canonical import at_origin, signature
from csgpt.dataset.orderings import VARIANTS, Variant, splits
from csgpt.dataset.shards import iter_rows, write_shards
from csgpt.dataset.sources import Source, copies, parse_sources
from csgpt.dataset.stats import write_source_cell_count_figure
from csgpt.dataset.subparts import draw_subparts, induced_edges
from csgpt.errors import CsgptError
from csgpt.script import read_script_file, reuse_names, write_pair

__all__ = [
    "DatasetOptions",
    "DatasetSummary",
    "Skipped",
    "build_dataset",
    "in_test_split",
    "iter_rows",
    "load_parts",
]

T = TypeVar("T")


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
        subparts: sub-parts drawn from each part of more than ``subpart_max_cells`` cells, which
            then stands for the part (0: every part is used whole).
        subpart_min_cells: fewest cells of a sub-part.
        subpart_max_cells: most cells of a sub-part; parts of at most this many cells are used whole.
    """

    variant: Variant = "order"
    max_orderings: int = 24
    seed: int = 0
    test_percent: int = 10
    shard_rows: int = 50_000
    workers: int = 2
    subparts: int = 0
    subpart_min_cells: int = 2
    subpart_max_cells: int = 10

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
        if self.subparts < 0:
            problems.append("subparts must be at least 0")
        if not 2 <= self.subpart_min_cells <= self.subpart_max_cells:
            problems.append("sub-part cells must satisfy 2 <= subpart_min_cells <= subpart_max_cells")
        if problems:
            raise CsgptError("dataset options: " + "; ".join(problems))


@dataclass(frozen=True)
class DatasetSummary:
    """What a build made.

    Attributes:
        parts: parts and sub-parts whose pairs are in the shards.
        duplicates: parts and sub-parts left out as copies of another.
        disconnected: parts (among ``parts``) whose cells do not all connect.
        rows: pairs by split, as written (train pairs repeated by their source's weight).
        cell_counts: parts and sub-parts by number of cells.
        skipped: parts and manifest lines left out as bad (``dataset.json`` has each reason).
        subparts: sub-parts among ``parts``.
        sources: per source: its kind, weight and licence, the source parts used (``parts``),
            the units kept by split (``units``), the pairs by split before weighting
            (``pairs``), the train pairs written (``train_rows``), and units by cell count and
            split (``cell_counts``).
    """

    parts: int
    duplicates: int
    disconnected: int
    rows: dict[str, int]
    cell_counts: dict[int, int]
    skipped: int = 0
    subparts: int = 0
    sources: dict[str, dict[str, Any]] = field(default_factory=dict)


@dataclass(frozen=True)
class Skipped:
    """A part (or a manifest line: ``part_id`` None) left out of the dataset, and why."""

    part_id: str | None
    reason: str
    source: str | None = None


@dataclass(frozen=True)
class _Unit:
    """A part or a sub-part: what gets orderings and pairs."""

    source: Source
    part_id: str
    cells: tuple[Cell, ...]
    subpart: str = ""
    source_cells: tuple[int, ...] | None = None  # a sub-part's cells, as indices into the source part
    edges: tuple[tuple[int, int], ...] | None = None  # a sub-part's contacts, known from its source part

    @property
    def name(self) -> str:
        """The part id, with ``~`` and the sub-part's name for a sub-part."""
        return self.part_id + (f"~{self.subpart}" if self.subpart else "")

    @property
    def key(self) -> str:
        return f"{self.source.name}/{self.name}"

    def ref(self) -> dict[str, str]:
        return {"source": self.source.name, "part_id": self.part_id, "subpart": self.subpart}


def in_test_split(part_id: str, test_percent: int) -> bool:
    """Whether a part belongs to the test split: decided by its id's hash alone."""
    return int(hashlib.sha256(part_id.encode()).hexdigest()[:8], 16) % 100 < test_percent


def load_parts(
    parts_dir: str | Path, skipped: list[Skipped] | None = None, steps: dict[str, str] | None = None
) -> list[tuple[str, tuple[Cell, ...]]]:
    """The converted parts of a ``csgpt convert`` folder, by part id.

    Args:
        parts_dir: the folder.
        skipped: where to record the parts and manifest lines left out, with their reasons: a
            manifest line that cannot be read, a part id that is no file name, a part file that
            is missing or that the script reader refuses (under the converter's
            :data:`~csgpt.convert.convert.PART_LIMITS`). Without it, the first such part raises.
        steps: where to record the STEP file each converted part came from, by part id.

    Raises:
        CsgptError: the folder has no manifest; without ``skipped``, a bad part.
    """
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
        if steps is not None:
            steps[pid] = str(r["source"])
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


def _checked(cells: Sequence[Cell]) -> Any:
    """The part's check (:class:`~csgpt.csg.PartCheck`); raises when its cells are bad."""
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
    return report


def _seed_of(options: DatasetOptions, *key: object) -> int:
    return int(hashlib.sha256(":".join(map(str, (options.seed, *key))).encode()).hexdigest()[:16], 16)


def _pairs_of(
    part_id: str, cells: tuple[Cell, ...], options: DatasetOptions, edges: Sequence[tuple[int, int]] | None = None
) -> dict[str, Any]:
    """Everything the shards need of one part or sub-part (the per-part work, run in a worker).

    ``edges`` are a sub-part's contacts, known from its checked source part; a whole part is checked here.
    """
    connected = True
    if edges is None:
        report = _checked(cells)
        edges = sorted(set(report.contacts) | set(report.overlaps))
        connected = report.connected
    rows, seen = [], set()
    rng = np.random.default_rng(_seed_of(options, part_id))
    for ordering, cut in splits(options.variant, len(cells), edges, options.max_orderings, rng):
        input_cells = [cells[i] for i in ordering[:cut]]
        output_cells = [cells[i] for i in ordering[cut:]]
        input_text, output_text = write_pair(input_cells, output_cells)
        if (input_text, output_text) in seen:
            continue
        seen.add((input_text, output_text))
        rows.append(
            {
                "input": input_text,
                "output": output_text,
                "reuse": reuse_names(input_text),
                "input_cells": cut,
                "output_cells": len(cells) - cut,
                "variant": options.variant,
                "ordering": list(ordering),
                "cut": cut,
                "text": "",
            }
        )
    return {"cells": len(cells), "connected": connected, "edges": [list(e) for e in edges], "rows": rows}


def _subparts_of(part_id: str, cells: tuple[Cell, ...], options: DatasetOptions) -> dict[str, Any]:
    """A large part's contact graph and its sub-parts, each with its signature (run in a worker)."""
    report = _checked(cells)
    edges = sorted(set(report.contacts) | set(report.overlaps))
    base = _seed_of(options, "subparts", part_id)
    drawn = draw_subparts(
        len(cells),
        edges,
        options.subparts,
        options.subpart_min_cells,
        options.subpart_max_cells,
        lambda k: np.random.default_rng([base, k]),
    )
    subparts = []
    for subset in drawn:
        moved = at_origin([cells[i] for i in subset])
        subparts.append({"cells": list(subset), "signature": signature(moved)})
    return {"edges": [list(e) for e in edges], "subparts": subparts}


def _digest(*values: object) -> str:
    return hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()[:8]


def _pairs_path(out: Path, unit: _Unit, options: DatasetOptions) -> Path:
    digest = _digest(options.variant, options.max_orderings, options.seed, unit.source_cells)
    return out / ".work" / f"{unit.source.name}.{unit.name}-{digest}.json"


def _subparts_path(out: Path, source: Source, part_id: str, options: DatasetOptions) -> Path:
    digest = _digest(options.seed, options.subparts, options.subpart_min_cells, options.subpart_max_cells)
    return out / ".work" / f"{source.name}.{part_id}-subparts-{digest}.json"


def _write_atomic(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _do_pairs(args: tuple[str, tuple[Cell, ...], DatasetOptions, list[list[int]] | None, str]) -> None:
    """One unit's pairs (drawn with the seed and its name), or why it is skipped, written to its work file."""
    part_id, cells, options, edges, path = args
    try:
        result = _pairs_of(part_id, cells, options, None if edges is None else [(i, j) for i, j in edges])
    except CsgptError as e:  # a bad part is skipped with its reason; the build goes on
        result = {"skipped": str(e)}
    _write_atomic(Path(path), json.dumps(result, sort_keys=True).encode())


def _do_subparts(args: tuple[str, tuple[Cell, ...], DatasetOptions, str]) -> None:
    """One large part's sub-parts, or why it is skipped, written to its work file."""
    part_id, cells, options, path = args
    try:
        result = _subparts_of(part_id, cells, options)
    except CsgptError as e:
        result = {"skipped": str(e)}
    _write_atomic(Path(path), json.dumps(result, sort_keys=True).encode())


def _run(work: Callable[[T], None], todo: list[T], total: int, workers: int, progress: bool, desc: str) -> None:
    """Run the per-part work that is not done yet, in processes, with a progress bar."""
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=total, initial=total - len(todo), unit="part", desc=desc)
    if workers > 1 and len(todo) > 1:
        with ProcessPoolExecutor(workers) as pool:
            for _ in pool.map(work, todo, chunksize=4):
                if bar is not None:
                    bar.update()
    else:
        for t in todo:
            work(t)
            if bar is not None:
                bar.update()
    if bar is not None:
        bar.close()


def _load(
    sources: Sequence[Source], skipped: list[Skipped], steps: dict[str, dict[str, str]]
) -> list[tuple[Source, str, tuple[Cell, ...]]]:
    """Every source's parts, moved to the origin, in source order then by part id (and into
    ``steps``, per source, the STEP file each came from)."""
    found = []
    for source in sources:
        mine: list[Skipped] = []
        for pid, cells in load_parts(source.path, mine, steps.setdefault(source.name, {})):
            try:
                found.append((source, pid, at_origin(cells)))
            except (CsgptError, ValueError, ArithmeticError) as e:  # a part the canonical form cannot take
                mine.append(Skipped(pid, f"cannot be moved to the origin: {type(e).__name__}: {e}"))
        skipped.extend(Skipped(s.part_id, s.reason, source.name) for s in mine)
    return found


def _units(
    parts: list[tuple[Source, str, tuple[Cell, ...]]],
    out: Path,
    options: DatasetOptions,
    progress: bool,
    skipped: list[Skipped],
) -> list[tuple[_Unit, str | None]]:
    """The parts and sub-parts to build pairs of, each with its signature (None: computed later)."""
    large = [(s, pid, cells) for s, pid, cells in parts if options.subparts and len(cells) > options.subpart_max_cells]
    todo = [(pid, cells, options, str(_subparts_path(out, s, pid, options))) for s, pid, cells in large]
    todo = [t for t in todo if not Path(t[3]).exists()]
    _run(_do_subparts, todo, len(large), options.workers, progress and bool(large), "sub-parts")
    units: list[tuple[_Unit, str | None]] = []
    for source, pid, cells in parts:
        if not (options.subparts and len(cells) > options.subpart_max_cells):
            units.append((_Unit(source, pid, cells), None))
            continue
        result = json.loads(_subparts_path(out, source, pid, options).read_text())
        if "skipped" in result:
            skipped.append(Skipped(pid, result["skipped"], source.name))
            continue
        edges = [tuple(e) for e in result["edges"]]
        for k, sub in enumerate(result["subparts"]):
            subset = tuple(sub["cells"])
            unit = _Unit(
                source,
                pid,
                at_origin([cells[i] for i in subset]),
                subpart=f"s{k:02d}",
                source_cells=subset,
                edges=tuple(induced_edges(subset, edges)),
            )
            units.append((unit, sub["signature"]))
    return units


def _deduplicated(
    units: list[tuple[_Unit, str | None]], skipped: list[Skipped]
) -> tuple[list[_Unit], list[dict[str, Any]]]:
    """The units that are no copy of an earlier one, and the copies with what they copy."""
    kept: list[_Unit] = []
    duplicates: list[dict[str, Any]] = []
    first: dict[str, _Unit] = {}
    for unit, sig in units:
        if sig is None:
            try:
                sig = signature(unit.cells)
            except (CsgptError, ValueError, ArithmeticError) as e:
                skipped.append(Skipped(unit.part_id, f"has no signature: {type(e).__name__}: {e}", unit.source.name))
                continue
        if sig in first:
            duplicates.append({**unit.ref(), "duplicate_of": first[sig].ref()})
        else:
            first[sig] = unit
            kept.append(unit)
    return kept, duplicates


def _sources_of(parts: str | Path | Source | Sequence[str | Path | Source]) -> list[Source]:
    if isinstance(parts, (str, Path, Source)):
        parts = [parts]
    sources = [p for p in parts if isinstance(p, Source)]
    plain = [p for p in parts if not isinstance(p, Source)]
    return sources + parse_sources(plain) if plain else sources


def build_dataset(
    parts: str | Path | Source | Sequence[str | Path | Source],
    output_dir: str | Path,
    options: DatasetOptions = DatasetOptions(),  # noqa: B008 (a frozen value)
    progress: bool = True,
) -> DatasetSummary:
    """Build the pairs of every converted part of the sources into ``output_dir``.

    Args:
        parts: a ``csgpt convert`` folder, a :class:`~csgpt.dataset.sources.Source`, or several
            (see :func:`~csgpt.dataset.sources.parse_sources` for ``NAME=DIR``).
        output_dir: the dataset folder.
        options: how to build.
        progress: show progress bars.

    Raises:
        CsgptError: bad options or sources, or a parts folder that is missing or broken.
    """
    options.check()
    sources = _sources_of(parts)
    out = Path(output_dir)
    (out / ".work").mkdir(parents=True, exist_ok=True)
    skipped: list[Skipped] = []
    steps: dict[str, dict[str, str]] = {}
    units, duplicates = _deduplicated(_units(_load(sources, skipped, steps), out, options, progress, skipped), skipped)

    todo = []
    for u in units:
        path = _pairs_path(out, u, options)
        if not path.exists():
            edges = None if u.edges is None else [list(e) for e in u.edges]
            todo.append((u.name, u.cells, options, edges, str(path)))
    _run(_do_pairs, todo, len(units), options.workers, progress, "dataset")

    results = []
    for unit in units:
        result = json.loads(_pairs_path(out, unit, options).read_text())
        if "skipped" in result:
            skipped.append(Skipped(unit.part_id, result["skipped"], unit.source.name))
        else:
            split = "test" if in_test_split(unit.part_id, options.test_percent) else "train"
            results.append((unit, split, result))
    rows = _rows(results, options)
    for old in out.glob("*.parquet"):
        old.unlink()
    shards = {split: write_shards(out, split, rows[split], options.shard_rows) for split in rows if rows[split]}
    summary = _summary(sources, results, rows, len(duplicates), len(skipped))
    _write_manifest(out, options, summary, shards, results, duplicates, skipped, sources, steps)
    _write_figures(out, summary)
    return summary


def _rows(results: list[tuple[_Unit, str, dict[str, Any]]], options: DatasetOptions) -> dict[str, list[dict[str, Any]]]:
    """The shards' rows by split; a train row as many times as its source's weight draws."""
    rows: dict[str, list[dict[str, Any]]] = {"train": [], "test": []}
    for unit, split, result in results:
        labels = {"part_id": unit.part_id, "source": unit.source.name, "source_kind": unit.source.kind,
                  "subpart": unit.subpart}  # fmt: skip
        for k, row in enumerate(result["rows"]):
            times = 1 if split == "test" else copies(unit.source.weight, options.seed, f"{unit.key}:{k}")
            rows[split].extend([{**labels, **row}] * times)
    return rows


def _summary(
    sources: Sequence[Source],
    results: list[tuple[_Unit, str, dict[str, Any]]],
    rows: dict[str, list[dict[str, Any]]],
    duplicates: int,
    skipped: int,
) -> DatasetSummary:
    cell_counts: dict[int, int] = {}
    per_source: dict[str, dict[str, Any]] = {}
    for s in sources:
        per_source[s.name] = {**s.record(), "parts": 0, "subparts": 0, "units": {"train": 0, "test": 0},
                              "pairs": {"train": 0, "test": 0}, "train_rows": 0,
                              "cell_counts": {"train": {}, "test": {}}}  # fmt: skip
    whole_parts: dict[str, set[str]] = {s.name: set() for s in sources}
    for unit, split, result in results:
        n = result["cells"]
        cell_counts[n] = cell_counts.get(n, 0) + 1
        entry = per_source[unit.source.name]
        whole_parts[unit.source.name].add(unit.part_id)
        entry["subparts"] += bool(unit.subpart)
        entry["units"][split] += 1
        entry["pairs"][split] += len(result["rows"])
        counts = entry["cell_counts"][split]
        counts[n] = counts.get(n, 0) + 1
    for name, entry in per_source.items():
        entry["parts"] = len(whole_parts[name])
        entry["train_rows"] = sum(r["source"] == name for r in rows["train"])
        entry["cell_counts"] = {k: dict(sorted(v.items())) for k, v in entry["cell_counts"].items()}
    return DatasetSummary(
        parts=len(results),
        duplicates=duplicates,
        disconnected=sum(not r["connected"] for _, _, r in results),
        rows={k: len(v) for k, v in rows.items()},
        cell_counts=dict(sorted(cell_counts.items())),
        skipped=skipped,
        subparts=sum(bool(u.subpart) for u, _, _ in results),
        sources=per_source,
    )


def _write_manifest(
    out: Path,
    options: DatasetOptions,
    summary: DatasetSummary,
    shards: dict[str, list[str]],
    results: list[tuple[_Unit, str, dict[str, Any]]],
    duplicates: list[dict[str, Any]],
    skipped: list[Skipped],
    sources: Sequence[Source],
    steps: dict[str, dict[str, str]],
) -> None:
    """``dataset.json``: options, sources and their mix, counts, where every part came from, what was left out."""
    parts = []
    for unit, split, result in results:
        entry = {**unit.ref(), "cells": result["cells"], "split": split, "pairs": len(result["rows"]),
                 "connected": result["connected"], "step": steps[unit.source.name].get(unit.part_id)}  # fmt: skip
        if unit.source_cells is not None:
            entry["source_cells"] = [f"C{i + 1}" for i in unit.source_cells]
        parts.append(entry)
    manifest = {
        "options": {k: v for k, v in asdict(options).items() if k != "workers"},
        "sources": [s.record() for s in sources],
        "summary": asdict(summary),
        "shards": shards,
        "parts": parts,
        "duplicates": duplicates,
        "skipped": [asdict(s) for s in skipped],
    }
    _write_atomic(out / "dataset.json", (json.dumps(manifest, indent=1, sort_keys=True) + "\n").encode())


def _write_figures(out: Path, summary: DatasetSummary) -> None:
    """The paper's Figure 4: every part and sub-part, and the test split alone, each source in its colour.

    The test split's figure is ``parts_by_cells_heldout.png``: a name holding ``test`` or ``train``
    would be taken for a shard by ``datasets.load_dataset``.
    """

    def by_source(splits: Sequence[str]) -> dict[str, dict[int, int]]:
        counts: dict[str, dict[int, int]] = {}
        for name, s in summary.sources.items():
            mine = counts.setdefault(name if len(summary.sources) > 1 else "", {})
            for split in splits:
                for n, k in s["cell_counts"][split].items():
                    mine[n] = mine.get(n, 0) + k
        return counts

    write_source_cell_count_figure(by_source(("train", "test")), out / "parts_by_cells.png")
    write_source_cell_count_figure(
        by_source(("test",)), out / "parts_by_cells_heldout.png", "Test split: parts by number of cells"
    )
