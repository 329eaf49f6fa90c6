"""The evaluation report: every table beside the paper's, the figures, and the numbers as JSON.

:func:`write_report` writes ``report.md`` (what was evaluated, Table 1 beside the paper's best
model, Figures 5 and 6, Table 3, the metric definitions) and ``report.json`` (the same numbers
and the identity). :func:`write_ablation` writes the augmentation ablation: Table 1 for several
variants side by side with the paper's.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from csgpt.dataset.orderings import VARIANTS
from csgpt.evaluate.figures import FIGURE5, FIGURE6, write_figures
from csgpt.evaluate.iou import MAX_TERMS
from csgpt.evaluate.paper import PAPER_BEST, PAPER_METRICS, PAPER_TABLE1, PAPER_TABLE3
from csgpt.evaluate.structure import PARAMETER_TOLERANCE

__all__ = [
    "ablation_table",
    "markdown_table",
    "number_text",
    "source_table",
    "table1",
    "table3",
    "write_ablation",
    "write_report",
]

NONE = "—"

EXTRA_METRICS: dict[str, str] = {
    "iou": "Volumetric IoU (mean where defined)",
    "cells_bounded_nonempty": "Bounded non-empty cells (share of cells)",
    "text_following": "Text following (mean score)",
}
"""Rows beyond the paper's Table 1."""


def number_text(value: Any, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return NONE
    if isinstance(value, int):  # bool too
        return str(int(value))
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    return lines + ["| " + " | ".join(row) + " |" for row in rows]


def _cell(value: Any) -> str:
    """An identity value for a table cell: JSON for anything structured, and no line breaks or pipes."""
    text = value if isinstance(value, str) else json.dumps(value, sort_keys=True, default=str)
    return text.replace("\n", " ").replace("|", "\\|")


def table1(summary: Mapping[str, Any], paper_variant: str = PAPER_BEST) -> list[str]:
    """Table 1 as Markdown lines: this run's numbers beside the paper's ``paper_variant`` column."""
    ours, defined = summary["table1"], summary.get("defined", {})
    paper = PAPER_TABLE1.get(paper_variant, {})
    rows = []
    for metric, name in PAPER_METRICS.items():
        value = number_text(ours.get(metric))
        if metric in defined and defined[metric] < ours["pairs"]:
            value += f" (of {defined[metric]})"
        rows.append([f"**{name}**" if metric == "syntax_logic" else name, value, number_text(paper.get(metric))])
    rows.append([EXTRA_METRICS["iou"], f"{number_text(ours.get('iou'))} (of {ours.get('iou_pairs', 0)})", NONE])
    rows.append(["Volumetric IoU, a missing IoU counted as 0", number_text(ours.get("iou_zero_filled")), NONE])
    rows.append([EXTRA_METRICS["cells_bounded_nonempty"], number_text(ours.get("cells_bounded_nonempty")), NONE])
    rejected = f"{number_text(ours.get('rejected_total'))} / {number_text(ours.get('rejected_mean'), 2)}"
    rows.append(["Candidates rejected (total / per pair)", rejected, NONE])
    rows.append(["A candidate passed every check (share of pairs)", number_text(ours.get("passed")), NONE])
    rows.append(["Seconds per pair (mean)", number_text(ours.get("seconds_mean"), 1), NONE])
    if ours.get("seconds_p50") is not None:
        spread = " / ".join(number_text(ours.get(k), 1) for k in ("seconds_p50", "seconds_p95", "seconds_max"))
        rows.append(["Seconds per pair (p50 / p95 / max)", spread, NONE])
    if ours.get("text_following_pairs"):
        score = f"{number_text(ours.get('text_following'))} (of {ours['text_following_pairs']})"
        rows.append([EXTRA_METRICS["text_following"], score, NONE])
        likeliest = number_text(ours.get("text_following_most_likely"))
        rows.append(
            ["Text following of the most likely candidate that passed (chosen without the text)", likeliest, NONE]
        )
    rows.append(["Pairs", number_text(ours["pairs"]), NONE])
    return markdown_table(["Metric", "This run", f"Paper ({paper_variant})"], rows)


def source_table(summary: Mapping[str, Any], paper_variant: str = PAPER_BEST) -> list[str]:
    """Table 1 for each source's pairs side by side (the real test split beside the synthetic one), as Markdown.

    Empty when the summary has no ``by_source`` (records that do not name their sources).
    """
    groups = summary.get("by_source") or {}
    if not groups:
        return []
    header = ["Metric"] + [f"{name} ({g['kind']})" if g["kind"] and g["kind"] != name else name
                           for name, g in groups.items()] + [f"Paper ({paper_variant})"]  # fmt: skip
    paper = PAPER_TABLE1.get(paper_variant, {})
    rows = []
    for metric, name in PAPER_METRICS.items():
        row = [f"**{name}**" if metric == "syntax_logic" else name]
        for g in groups.values():
            value = number_text(g["table1"].get(metric))
            if metric in g["defined"] and g["defined"][metric] < g["table1"]["pairs"]:
                value += f" (of {g['defined'][metric]})"
            row.append(value)
        rows.append([*row, number_text(paper.get(metric))])
    extra = [("iou", EXTRA_METRICS["iou"]), ("passed", "A candidate passed every check (share of pairs)"),
             ("seconds_mean", "Seconds per pair (mean)"), ("seconds_p50", "Seconds per pair (p50)"),
             ("seconds_p95", "Seconds per pair (p95)"), ("seconds_max", "Seconds per pair (max)"),
             ("pairs", "Pairs")]  # fmt: skip
    for metric, name in extra:
        digits = 1 if metric.startswith("seconds") else 3
        rows.append([name, *(number_text(g["table1"].get(metric), digits) for g in groups.values()), NONE])
    return markdown_table(header, rows)


def table3(summary: Mapping[str, Any]) -> list[str]:
    """Table 3 as Markdown lines: same structure by ground-truth cells, per model, and the paper's rows."""
    t3 = summary["table3"]
    cells = list(t3["truth_cells"])
    paper_cells = sorted({c for row in PAPER_TABLE3.values() for c in row})
    columns = sorted(set(cells) | set(paper_cells))
    rows = []
    for tag, row in t3["models"].items():
        shares = dict(zip(cells, row["shares"]))
        pairs = dict(zip(cells, row["pairs"]))
        rows.append(
            [tag] + [f"{number_text(shares.get(c), 2)} ({pairs.get(c, 0)})" if pairs.get(c) else NONE for c in columns]
        )
    for tag, name in (("no_text", "Paper, without text"), ("text", "Paper, with text")):
        rows.append([name] + [number_text(PAPER_TABLE3[tag].get(c), 2) for c in columns])
    return markdown_table(["Model \\ ground-truth cells", *map(str, columns)], rows)


def _definitions() -> list[str]:
    return [
        "- *Correct syntax*: the completion reads with the project's safe reader after its input, and every "
        "surface it refers to is defined.",
        "- *All cells connected*: input and completion cells form one piece (contact patches of positive area, "
        "or overlaps). *No overlapping cells*: no two of them share positive volume. *Correct syntax & logic*: "
        "the three together.",
        "- *All surfaces used*: every surface on the reuse line is a surface of a completion cell (by value).",
        "- *Same structure*: the completion and the ground truth, both written as the script writer would after "
        "the input (new surfaces numbered by first use), are equal with every number masked; the order of cells "
        "and of half-spaces counts, as in the paper's textual comparison. *Same parameters*: also every number "
        f"within {PARAMETER_TOLERANCE} mm.",
        "- *Volumetric IoU*: exact volumes of the unions of completion cells and of ground-truth cells "
        "(inclusion-exclusion where completion cells overlap one another); 0 when a completion cell is "
        f"unbounded; missing when the completion does not read or would need over {MAX_TERMS} terms. Cells with "
        "general planes are measured on the CAD kernel.",
        "- *Bounded non-empty cells*: completion cells of finite, positive volume, over all completion cells "
        "that were checked.",
        "- *Text following*: the share of the facts a pair's text names (pieces, their holes, diameters, "
        "placement, how many in all) that the describer finds in the completion; 0 without a completion. With a "
        "text, the completion is the passed candidate with most of what the text says (the same reading), so "
        "the row after it gives the most likely passed candidate's score: what the model writes first.",
        "- A completion that does not read fails every boolean and has no IoU and no cell count (Figure 5 leaves "
        "it out).",
    ]


def write_report(
    summary: Mapping[str, Any], out_dir: str | Path, identity: Mapping[str, Any], *, paper_variant: str = PAPER_BEST
) -> Path:
    """Write ``report.md``, ``report.json`` and the figures (:func:`~csgpt.evaluate.figures.write_figures`).

    Args:
        summary: a :func:`~csgpt.evaluate.summary.summarize` result.
        out_dir: the folder to write into (made if missing).
        identity: what was evaluated, shown as given: model folder, its card's name and hash,
            data folder, split, decoding settings, wall time, and anything else worth keeping.
        paper_variant: the paper's Table 1 column to compare with (its best model by default).

    Returns:
        The path of ``report.md``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_figures(dict(summary), out)
    f5 = summary["figure5"]
    lines = [f"# csgpt evaluation: {summary.get('model', '')}", "", "## What was evaluated", ""]
    lines += markdown_table(["Item", "Value"], [[str(k), _cell(v)] for k, v in identity.items()])
    lines += ["", "## Table 1", "", *table1(summary, paper_variant), ""]
    by_source = source_table(summary, paper_variant)
    if by_source:
        lines += [
            "## Table 1 by source: the real test split beside the synthetic one",
            "",
            "The same completions as Table 1, grouped by the source of each pair's part (the dataset's `source` "
            "column; `real` is every real source together). The test split holds out whole source parts: no "
            "sub-part of a test part is in the train split.",
            "",
            *by_source,
            "",
        ]
    lines += [
        "## Figure 5: generated cells by ground-truth cells",
        "",
        f"![Figure 5]({FIGURE5}.png)",
        "",
        f"Each row is divided by its number of pairs; each square shows its share and (its count). "
        f"{f5['unread']} completions that do not read have no cell count and are left out. "
        f"Numbers: [{FIGURE5}.csv]({FIGURE5}.csv).",
        "",
        "## Figure 6: share with the ground truth's structure",
        "",
        f"![Figure 6]({FIGURE6}.png)",
        "",
        f"By cells in the input (rows) and in the ground truth (columns); each square shows the share and (its "
        f"number of pairs). Numbers: [{FIGURE6}.csv]({FIGURE6}.csv).",
        "",
        "## Table 3: same structure by ground-truth cells",
        "",
        "Share (pairs) for each model evaluated, and the paper's Table 3.",
        "",
        *table3(summary),
        "",
        "## Definitions",
        "",
        *_definitions(),
        "",
    ]
    report = out / "report.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    numbers = {
        "identity": dict(identity),
        "summary": dict(summary),
        "paper": {"variant": paper_variant, "table1": PAPER_TABLE1, "table3": PAPER_TABLE3},
        "definitions": {"parameter_tolerance_mm": PARAMETER_TOLERANCE, "iou_max_terms": MAX_TERMS},
    }
    (out / "report.json").write_text(json.dumps(numbers, indent=2, default=str) + "\n", encoding="utf-8")
    return report


def _variants(summaries: Mapping[str, Mapping[str, Any]]) -> list[str]:
    return [v for v in VARIANTS if v in summaries] + [v for v in summaries if v not in VARIANTS]


def ablation_table(summaries: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """The augmentation ablation as Markdown lines: Table 1 for each variant, ours beside the paper's.

    Args:
        summaries: a :func:`~csgpt.evaluate.summary.summarize` result per variant (``none``,
            ``cut``, ``order``, ``cut_order``; other names get no paper column).
    """
    variants = _variants(summaries)
    header = ["Metric"]
    for v in variants:
        header += [f"{v} (this run)", f"{v} (paper)"]
    rows = []
    for metric, name in [*PAPER_METRICS.items(), ("iou", EXTRA_METRICS["iou"]), ("pairs", "Pairs")]:
        row = [name]
        for v in variants:
            row += [number_text(summaries[v]["table1"].get(metric)), number_text(PAPER_TABLE1.get(v, {}).get(metric))]
        rows.append(row)
    return markdown_table(header, rows)


def write_ablation(summaries: Mapping[str, Mapping[str, Any]], out_dir: str | Path) -> Path:
    """Write ``ablation.md`` (see :func:`ablation_table`) and ``ablation.json`` (each variant's Table 1, the paper's).

    Returns:
        The path of ``ablation.md``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        "# Augmentation ablation (the paper's Table 1)",
        "",
        "Each variant's model, evaluated on the same test pairs, beside the paper's column for that variant.",
        "",
        *ablation_table(summaries),
        "",
    ]
    path = out / "ablation.md"
    path.write_text("\n".join(lines), encoding="utf-8")
    numbers = {
        "variants": {v: dict(summaries[v]["table1"]) for v in _variants(summaries)},
        "paper": PAPER_TABLE1,
    }
    (out / "ablation.json").write_text(json.dumps(numbers, indent=2) + "\n", encoding="utf-8")
    return path
