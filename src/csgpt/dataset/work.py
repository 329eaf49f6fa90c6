"""The per-part work of a build, in worker processes, each result kept in a work file.

A large part's contact graph and sub-parts, and each unit's pairs, are written to ``<out>/.work/``
under a name that holds the options they depend on; a stopped build started again finds them
there and does only the rest.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from csgpt.cad.checks import check_cells
from csgpt.csg.cells import Cell
from csgpt.dataset.canonical import at_origin, signature
from csgpt.dataset.options import DatasetOptions
from csgpt.dataset.orderings import splits
from csgpt.dataset.sources import Source
from csgpt.dataset.subparts import draw_subparts, induced_edges
from csgpt.dataset.units import Skipped, Unit
from csgpt.errors import CsgptError
from csgpt.script import reuse_names, write_pair

__all__ = ["build_pairs", "with_subparts", "write_atomic"]

T = TypeVar("T")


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


def _pairs_path(out: Path, unit: Unit, options: DatasetOptions) -> Path:
    digest = _digest(options.variant, options.max_orderings, options.seed, unit.source_cells)
    return out / ".work" / f"{unit.source.name}.{unit.name}-{digest}.json"


def _subparts_path(out: Path, source: Source, part_id: str, options: DatasetOptions) -> Path:
    digest = _digest(options.seed, options.subparts, options.subpart_min_cells, options.subpart_max_cells)
    return out / ".work" / f"{source.name}.{part_id}-subparts-{digest}.json"


def write_atomic(path: Path, data: bytes) -> None:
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
    write_atomic(Path(path), json.dumps(result, sort_keys=True).encode())


def _do_subparts(args: tuple[str, tuple[Cell, ...], DatasetOptions, str]) -> None:
    """One large part's sub-parts, or why it is skipped, written to its work file."""
    part_id, cells, options, path = args
    try:
        result = _subparts_of(part_id, cells, options)
    except CsgptError as e:
        result = {"skipped": str(e)}
    write_atomic(Path(path), json.dumps(result, sort_keys=True).encode())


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


def with_subparts(
    parts: list[tuple[Source, str, tuple[Cell, ...]]],
    out: Path,
    options: DatasetOptions,
    progress: bool,
    skipped: list[Skipped],
) -> list[tuple[Unit, str | None]]:
    """The parts and sub-parts to build pairs of, each with its signature (None: computed later)."""
    large = [(s, pid, cells) for s, pid, cells in parts if options.subparts and len(cells) > options.subpart_max_cells]
    todo = [(pid, cells, options, str(_subparts_path(out, s, pid, options))) for s, pid, cells in large]
    todo = [t for t in todo if not Path(t[3]).exists()]
    _run(_do_subparts, todo, len(large), options.workers, progress and bool(large), "sub-parts")
    units: list[tuple[Unit, str | None]] = []
    for source, pid, cells in parts:
        if not (options.subparts and len(cells) > options.subpart_max_cells):
            units.append((Unit(source, pid, cells), None))
            continue
        result = json.loads(_subparts_path(out, source, pid, options).read_text())
        if "skipped" in result:
            skipped.append(Skipped(pid, result["skipped"], source.name))
            continue
        edges = [tuple(e) for e in result["edges"]]
        for k, sub in enumerate(result["subparts"]):
            subset = tuple(sub["cells"])
            unit = Unit(
                source,
                pid,
                at_origin([cells[i] for i in subset]),
                subpart=f"s{k:02d}",
                source_cells=subset,
                edges=tuple(induced_edges(subset, edges)),
            )
            units.append((unit, sub["signature"]))
    return units


def build_pairs(
    units: Sequence[Unit], out: Path, options: DatasetOptions, progress: bool, skipped: list[Skipped]
) -> list[tuple[Unit, dict[str, Any]]]:
    """Each unit's pairs, built where its work file is missing, in unit order; a bad unit goes to ``skipped``."""
    todo = []
    for u in units:
        path = _pairs_path(out, u, options)
        if not path.exists():
            edges = None if u.edges is None else [list(e) for e in u.edges]
            todo.append((u.name, u.cells, options, edges, str(path)))
    _run(_do_pairs, todo, len(units), options.workers, progress, "dataset")
    built = []
    for unit in units:
        result = json.loads(_pairs_path(out, unit, options).read_text())
        if "skipped" in result:
            skipped.append(Skipped(unit.part_id, result["skipped"], unit.source.name))
        else:
            built.append((unit, result))
    return built
