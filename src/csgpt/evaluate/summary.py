"""From per-pair records (:func:`~csgpt.evaluate.metrics.pair_metrics`) to the paper's tables and matrices.

- Table 1: the share of pairs for which each boolean metric holds (over the pairs where it is
  defined), the mean IoU over the pairs that have one, the share of bounded non-empty cells
  over all completion cells, the candidates rejected (from the driver's ``rejected`` key) and
  the mean text-following score.
- Figure 5: completions by their cell count (columns) for each ground-truth cell count (rows),
  each row divided by its number of pairs; only completions that read have a cell count.
- Figure 6: the share of completions with the ground truth's structure for each pair of input
  and ground-truth cell counts.
- Table 3: the share with the ground truth's structure by ground-truth cell count, one row per
  model (the records' ``model`` key, e.g. ``text`` and ``no_text``).
- By source: Table 1 for the pairs of each source (the records' ``source`` and ``source_kind``
  keys, from the dataset's rows), for all real sources together and for all pairs, so that the real
  test split and the synthetic one are read side by side.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from csgpt.evaluate.metrics import BOOLEAN_METRICS

__all__ = ["DEFAULT_MODEL", "quantile", "summarize"]

DEFAULT_MODEL = "model"
"""The model tag of a record that has no ``model`` key."""

Record = Mapping[str, Any]


def _tag(record: Record) -> str:
    return str(record.get("model", DEFAULT_MODEL))


def _mean(values: Iterable[float | bool | None]) -> tuple[float | None, int]:
    """The mean of the values that are not ``None``, and how many there were."""
    kept = [float(v) for v in values if v is not None]
    return (sum(kept) / len(kept) if kept else None), len(kept)


def quantile(ordered: Sequence[float], share: float) -> float | None:
    """The value below which ``share`` of ``ordered`` lies (nearest rank; the largest at 1)."""
    if not ordered:
        return None
    return ordered[min(len(ordered) - 1, max(0, math.ceil(share * len(ordered)) - 1))]


def _share(part: int, whole: int) -> float | None:
    return part / whole if whole else None


def _table1(records: Sequence[Record]) -> tuple[dict[str, Any], dict[str, int]]:
    table: dict[str, Any] = {"pairs": len(records)}
    defined: dict[str, int] = {}
    for metric in BOOLEAN_METRICS:
        table[metric], defined[metric] = _mean(r.get(metric) for r in records)
    table["iou"], table["iou_pairs"] = _mean(r.get("iou") for r in records)
    table["iou_zero_filled"] = _mean(r.get("iou") or 0.0 for r in records)[0]
    checked = [r for r in records if r.get("cells_bounded_nonempty") is not None]
    table["cells_bounded_nonempty"] = _share(
        sum(r["bounded_nonempty_cells"] for r in checked), sum(r["generated_cells"] for r in checked)
    )
    table["passed"], table["passed_pairs"] = _mean(r.get("passed") for r in records)
    table["seconds_mean"] = _mean(r.get("seconds") for r in records)[0]
    seconds = sorted(r["seconds"] for r in records if r.get("seconds") is not None)
    for name, share in (("seconds_p50", 0.5), ("seconds_p95", 0.95), ("seconds_max", 1.0)):
        table[name] = quantile(seconds, share)
    rejected = [r["rejected"] for r in records if r.get("rejected") is not None]
    table["rejected_total"] = sum(rejected) if rejected else None
    table["rejected_mean"] = _mean(rejected)[0]
    scores = (r["text_following"].get("score") for r in records if r.get("text_following"))
    table["text_following"], table["text_following_pairs"] = _mean(scores)
    table["text_following_most_likely"] = _mean(
        r.get("text_following_most_likely") or 0.0 for r in records if r.get("text_following")
    )[0]
    return table, defined


def _figure5(records: Sequence[Record]) -> dict[str, Any]:
    counted = [r for r in records if r.get("generated_cells") is not None]
    rows = max((r["truth_cells"] for r in records), default=0)
    columns = max([rows, *(r["generated_cells"] for r in counted)])
    counts = [[0] * columns for _ in range(rows)]
    for r in counted:
        counts[r["truth_cells"] - 1][r["generated_cells"] - 1] += 1
    return {
        "truth_cells": list(range(1, rows + 1)),
        "generated_cells": list(range(1, columns + 1)),
        "counts": counts,
        "shares": [[_share(c, sum(row)) for c in row] for row in counts],
        "row_pairs": [sum(row) for row in counts],
        "unread": len(records) - len(counted),
    }


def _figure6(records: Sequence[Record]) -> dict[str, Any]:
    rows = max((r["input_cells"] for r in records), default=0)
    columns = max((r["truth_cells"] for r in records), default=0)
    pairs = [[0] * columns for _ in range(rows)]
    same = [[0] * columns for _ in range(rows)]
    for r in records:
        pairs[r["input_cells"] - 1][r["truth_cells"] - 1] += 1
        same[r["input_cells"] - 1][r["truth_cells"] - 1] += bool(r.get("same_structure"))
    return {
        "input_cells": list(range(1, rows + 1)),
        "truth_cells": list(range(1, columns + 1)),
        "pairs": pairs,
        "same_structure": same,
        "shares": [[_share(s, p) for s, p in zip(srow, prow)] for srow, prow in zip(same, pairs)],
    }


def _table3(records: Sequence[Record]) -> dict[str, Any]:
    columns = max((r["truth_cells"] for r in records), default=0)
    rows: dict[str, Any] = {}
    for tag in sorted({_tag(r) for r in records}):
        pairs, same = [0] * columns, [0] * columns
        for r in records:
            if _tag(r) == tag:
                pairs[r["truth_cells"] - 1] += 1
                same[r["truth_cells"] - 1] += bool(r.get("same_structure"))
        rows[tag] = {"pairs": pairs, "same_structure": same, "shares": [_share(s, p) for s, p in zip(same, pairs)]}
    return {"truth_cells": list(range(1, columns + 1)), "models": rows}


REAL = "real"
"""The group of every pair whose source is of kind real."""

ALL = "all"


def _by_source(records: Sequence[Record]) -> dict[str, Any]:
    """Table 1 per source, for the real sources together and for all; empty when no record names its source."""
    if not any(r.get("source") for r in records):
        return {}
    groups: dict[str, list[Record]] = {}
    kinds: dict[str, str] = {}
    for r in records:
        name = str(r.get("source") or "unknown")
        groups.setdefault(name, []).append(r)
        kinds[name] = str(r.get("source_kind") or "unknown")
    columns = {name: (kinds[name], groups[name]) for name in sorted(groups)}
    real = [r for r in records if r.get("source_kind") == REAL]
    if real and len(real) < len(records) or sum(k == REAL for k in kinds.values()) > 1:
        columns[REAL] = (REAL, real)  # the real sources together, beside the synthetic one
    if len(groups) > 1:
        columns[ALL] = ("", list(records))
    out = {}
    for name, (kind, chosen) in columns.items():
        table, defined = _table1(chosen)
        out[name] = {"kind": kind, "table1": table, "defined": defined}
    return out


def summarize(records: Sequence[Record], *, model: str | None = None) -> dict[str, Any]:
    """Table 1, Figures 5 and 6 and Table 3 from per-pair records, as plain JSON-able values.

    Args:
        records: the records of :func:`~csgpt.evaluate.metrics.pair_metrics`, with the driver's
            ``rejected`` (candidates rejected before this one) and, when several models are
            evaluated, ``model`` keys.
        model: the model whose records Table 1 and the figures describe; Table 3 always has a row
            for every model among ``records``. May be left out when the records are of one model.

    Returns:
        ``model``; ``table1`` (metric: value, plus ``pairs``, ``iou_pairs``, ``iou_zero_filled``
        (IoU with a missing one counted as 0), ``rejected_total``, ``rejected_mean``,
        ``text_following`` and ``text_following_pairs``); ``defined`` (for each boolean, over how
        many pairs it is defined); ``figure5``; ``figure6``; ``table3``. Matrix rows and columns
        count cells from 1; a share is ``None`` where there is no pair.

    Raises:
        ValueError: ``model`` is left out and the records are of several models, or no record is of ``model``.
    """
    tags = sorted({_tag(r) for r in records})
    if model is None:
        if len(tags) > 1:
            raise ValueError(f"the records are of {len(tags)} models ({', '.join(tags)}): pass model= to pick one")
        model = tags[0] if tags else DEFAULT_MODEL
    chosen = [r for r in records if _tag(r) == model]
    if records and not chosen:
        raise ValueError(f"no record is of model {model!r}: the records are of {', '.join(tags)}")
    table1, defined = _table1(chosen)
    return {
        "model": model,
        "table1": table1,
        "defined": defined,
        "figure5": _figure5(chosen),
        "figure6": _figure6(chosen),
        "table3": _table3(records),
        "by_source": _by_source(chosen),
    }
