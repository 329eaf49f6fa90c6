"""What a build made: its summary, ``dataset.json`` and the figures of its parts by cell count."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from csgpt.dataset.options import DatasetOptions
from csgpt.dataset.sources import Source
from csgpt.dataset.stats import write_source_cell_count_figure
from csgpt.dataset.units import Skipped, Unit
from csgpt.dataset.work import write_atomic

__all__ = ["DatasetSummary", "summarize", "write_figures", "write_manifest"]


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


def summarize(
    sources: Sequence[Source],
    results: list[tuple[Unit, str, dict[str, Any]]],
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


def write_manifest(
    out: Path,
    options: DatasetOptions,
    summary: DatasetSummary,
    shards: dict[str, list[str]],
    results: list[tuple[Unit, str, dict[str, Any]]],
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
    write_atomic(out / "dataset.json", (json.dumps(manifest, indent=1, sort_keys=True) + "\n").encode())


def write_figures(out: Path, summary: DatasetSummary) -> None:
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
