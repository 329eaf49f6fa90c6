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
``<out>/.work/`` (:mod:`csgpt.dataset.work`); a stopped build started again reuses them, and the
shards are assembled from them in unit order, so the same inputs and seed give the same bytes.
The parts are read and deduplicated in :mod:`csgpt.dataset.units`, and the summary, ``dataset.json``
and the figures are written by :mod:`csgpt.dataset.manifest`.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from csgpt.dataset.manifest import DatasetSummary, summarize, write_figures, write_manifest
from csgpt.dataset.options import DatasetOptions
from csgpt.dataset.shards import iter_rows, write_shards
from csgpt.dataset.sources import Source, copies, parse_sources
from csgpt.dataset.units import Skipped, Unit, deduplicated, load_parts, load_sources
from csgpt.dataset.work import build_pairs, with_subparts

__all__ = [
    "DatasetOptions",
    "DatasetSummary",
    "Skipped",
    "build_dataset",
    "in_test_split",
    "iter_rows",
    "load_parts",
]

_Split = list[tuple[Unit, str, dict[str, Any]]]
"""Each unit built, its split, and its pairs (and what the shards need of it)."""


def in_test_split(part_id: str, test_percent: int) -> bool:
    """Whether a part belongs to the test split: decided by its id's hash alone."""
    return int(hashlib.sha256(part_id.encode()).hexdigest()[:8], 16) % 100 < test_percent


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
    loaded = load_sources(sources, skipped, steps)
    units, duplicates = deduplicated(with_subparts(loaded, out, options, progress, skipped), skipped)
    results = _split(build_pairs(units, out, options, progress, skipped), options)
    rows = _rows(results, options)
    shards = _write_shards(out, rows, options)
    summary = summarize(sources, results, rows, len(duplicates), len(skipped))
    write_manifest(out, options, summary, shards, results, duplicates, skipped, sources, steps)
    write_figures(out, summary)
    return summary


def _sources_of(parts: str | Path | Source | Sequence[str | Path | Source]) -> list[Source]:
    if isinstance(parts, (str, Path, Source)):
        parts = [parts]
    sources = [p for p in parts if isinstance(p, Source)]
    plain = [p for p in parts if not isinstance(p, Source)]
    return sources + parse_sources(plain) if plain else sources


def _split(built: list[tuple[Unit, dict[str, Any]]], options: DatasetOptions) -> _Split:
    """Each unit with its split: its source part's (:func:`in_test_split`)."""
    return [
        (unit, "test" if in_test_split(unit.part_id, options.test_percent) else "train", result)
        for unit, result in built
    ]


def _rows(results: _Split, options: DatasetOptions) -> dict[str, list[dict[str, Any]]]:
    """The shards' rows by split; a train row as many times as its source's weight draws."""
    rows: dict[str, list[dict[str, Any]]] = {"train": [], "test": []}
    for unit, split, result in results:
        labels = {"part_id": unit.part_id, "source": unit.source.name, "source_kind": unit.source.kind,
                  "subpart": unit.subpart}  # fmt: skip
        for k, row in enumerate(result["rows"]):
            times = 1 if split == "test" else copies(unit.source.weight, options.seed, f"{unit.key}:{k}")
            rows[split].extend([{**labels, **row}] * times)
    return rows


def _write_shards(out: Path, rows: dict[str, list[dict[str, Any]]], options: DatasetOptions) -> dict[str, list[str]]:
    """The shards of each split that has rows, in place of those of an earlier build."""
    for old in out.glob("*.parquet"):
        old.unlink()
    return {split: write_shards(out, split, rows[split], options.shard_rows) for split in rows if rows[split]}
