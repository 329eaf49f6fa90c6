"""Measuring an edit model on held-out edits: valid, exact, cells kept, damage, seconds.

Each row of the split (``csgpt dataset --edits``, ``--removals`` and ``--holes`` rows; the test split holds
before parts whose family parameters, or part ids, training never saw) is edited by its plainest
instruction (or another phrasing of it) and scored against its after part (:func:`csgpt.edit.checks.score_edit`):

* **valid**: an answer passed every check of :data:`csgpt.edit.checks.EDIT_CHECKS`;
* **exact**: the result is the after part, cell for cell;
* **kept**: of the cells the after part keeps from the part before, the share the result kept
  unchanged (summed over the edits);
* **damaged**: edits whose result lost a cell the after part keeps, one the instruction did not name;
* **exact among the passed**: edits where some answer that passed the checks was exact, chosen or not
  (what a better ranking of the answers could reach);
* **seconds**: of the search, p50, p95 and max.

An edit whose part the model refuses (its prompt longer than the model reads) counts as no valid
answer, with the reason in its record.

Records go to ``records.jsonl`` as each edit is done, and a run given the same command continues;
``report.json`` and ``report.md`` hold the figures, overall and by edit kind.
"""

from __future__ import annotations

import json
import random
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from csgpt.complete.settings import DecodingConfig
from csgpt.dataset.holes import HOLE_KINDS
from csgpt.errors import CsgptError
from csgpt.evaluate.report import markdown_table, number_text
from csgpt.evaluate.summary import quantile
from csgpt.script.edits import CHANGE_PREFIX

FAMILY_EDITS = "family edits"
"""The group of the triples' edits: a parameter of a generator's family changed (``csgpt synth --edits``)."""
REMOVALS = "removals"
"""The group of the removals: one feature's cell removed from a part, real ones among them (``--removals``)."""
HOLES = "holes and pins"
"""The group of the hole edits: one hole or pin of a part made wider, narrower or moved, real ones among them
(``--holes``)."""

__all__ = ["EditEvaluateOptions", "evaluate_edits", "report_lines", "summarize_edits"]


@dataclass(frozen=True)
class EditEvaluateOptions:
    """What to measure: the split, how many edits (drawn with the decoding seed), the decoding settings, and which
    phrasing of each instruction (0: the plainest; an edit of fewer phrasings takes its last)."""

    split: str = "test"
    limit: int | None = None
    decoding: DecodingConfig = field(default_factory=DecodingConfig)
    phrasing: int = 0


def _rows(data_dir: Path, options: EditEvaluateOptions) -> list[dict[str, Any]]:
    import pyarrow.parquet as pq

    shards = sorted(data_dir.glob(f"{options.split}-*.parquet"))
    rows = [r for shard in shards for r in pq.read_table(shard).to_pylist() if "kept" in r]
    if not rows:
        raise CsgptError(
            f"{data_dir}: no {options.split} edit rows; write them with `csgpt dataset PARTS --edits EDITS.jsonl -o "
            f"{data_dir}` (or --removals)"
        )
    rows.sort(key=lambda r: r["edit_id"])
    if options.limit is not None and options.limit < len(rows):
        rows = random.Random(options.decoding.seed).sample(rows, options.limit)
    return rows


def summarize_edits(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The figures over records: overall, by group (:data:`FAMILY_EDITS`, :data:`REMOVALS`, :data:`HOLES`) and by
    ``family/kind``."""

    def figures(group: Sequence[dict[str, Any]]) -> dict[str, Any]:
        seconds = sorted(r["seconds"] for r in group)
        to_keep = sum(r["to_keep"] for r in group)
        return {
            "edits": len(group),
            "valid": sum(r["valid"] for r in group) / len(group),
            "exact": sum(r["exact"] for r in group) / len(group),
            "kept": sum(r["kept"] for r in group) / to_keep if to_keep else None,
            "damaged": sum(bool(r["damaged"]) for r in group),
            "seconds_p50": quantile(seconds, 0.5),
            "seconds_p95": quantile(seconds, 0.95),
            "seconds_max": seconds[-1] if seconds else None,
        }

    if not records:
        return {"edits": 0}
    changes = [r for r in records if r["target"].startswith(CHANGE_PREFIX)]
    named = [r for r in changes if r["answer"] and r["answer"].split("\n", 1)[0] == r["target"].split("\n", 1)[0]]
    kinds: dict[str, list[dict[str, Any]]] = {}
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        kinds.setdefault(f"{r['family']}/{r['kind']}", []).append(r)
        group = REMOVALS if r["kind"] == "remove_cell" else HOLES if r["kind"] in HOLE_KINDS else FAMILY_EDITS
        groups.setdefault(group, []).append(r)
    return {
        **figures(records),
        # the edits a change answers: how many, how many answers named its surfaces, how many were exact
        "changes": {"edits": len(changes), "surfaces_named": len(named), "exact": sum(r["exact"] for r in changes)},
        "exact_among_passed": sum(r.get("exact_among_passed", r["exact"]) for r in records) / len(records),
        "by_group": {k: figures(v) for k, v in sorted(groups.items())},
        "by_kind": {k: figures(v) for k, v in sorted(kinds.items())},
    }


def report_lines(summary: dict[str, Any]) -> list[str]:
    """The summary as a Markdown table: all edits, the two groups, then each kind."""
    header = ["edits", "n", "valid", "exact", "kept", "damaged", "s p50", "s p95", "s max"]
    groups = [("all", summary), *summary.get("by_group", {}).items(), *summary.get("by_kind", {}).items()]
    rows = [
        [
            name,
            number_text(g["edits"]),
            *(number_text(g[k]) for k in ("valid", "exact", "kept")),
            number_text(g["damaged"]),
            *(number_text(g[k], 1) for k in ("seconds_p50", "seconds_p95", "seconds_max")),
        ]
        for name, g in groups
        if g.get("edits")
    ]
    lines = markdown_table(header, rows)
    if "exact_among_passed" in summary:
        lines += [
            "",
            f"Some answer that passed was exact for {number_text(summary['exact_among_passed'])} of the edits.",
        ]
    changes = summary.get("changes")
    if changes and changes["edits"]:
        lines += [
            "",
            f"Of the {changes['edits']} edits answered by a change, {changes['surfaces_named']} answers named its "
            f"surfaces and {changes['exact']} were exact.",
        ]
    return lines


def evaluate_edits(
    model: str | Path | None,
    data_dir: str | Path,
    output_dir: str | Path,
    options: EditEvaluateOptions = EditEvaluateOptions(),
    progress: bool = True,
) -> dict[str, Any]:
    """Edit every drawn row of the split with the model and write the records and the report.

    Raises:
        CsgptError: no edit rows in the split, or the model is missing.
    """
    from csgpt.complete.model import load_model
    from csgpt.edit import default_edit_model_dir, edit, score_edit

    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = _rows(Path(data_dir), options)
    loaded = load_model(model or default_edit_model_dir())
    path = out / "records.jsonl"
    done = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if line.strip():
                record = json.loads(line)
                done[record["edit_id"]] = record
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(rows), desc="evaluate --task edit", unit="edit", initial=len(done))
    said = {row["edit_id"]: row["instructions"][min(options.phrasing, len(row["instructions"]) - 1)] for row in rows}
    other = next((r for k, r in done.items() if k in said and r["instruction"] != said[k]), None)
    if other is not None:
        raise CsgptError(
            f"{path} holds another run's edits (instruction {other['instruction']!r}, not {said[other['edit_id']]!r}): "
            "give another -o folder"
        )
    with path.open("a") as f:
        for row in rows:
            if row["edit_id"] in done:
                continue
            try:
                result = edit(row["before"], said[row["edit_id"]], loaded, options.decoding)
            except CsgptError as e:  # a part the model cannot read (too long a prompt): no answer, counted
                result, refused = None, str(e)
            score = score_edit(result.cells if result is not None and result.passed else None, row)
            answers = [c.verdict.answer for c in result.candidates if c.passed] if result is not None else []
            passed = [answer.cells for answer in answers if answer is not None]
            record = {
                "edit_id": row["edit_id"],
                "family": row["family"],
                "kind": row["kind"],
                "instruction": said[row["edit_id"]],
                "valid": result is not None and result.passed,
                "exact": score.exact,
                "exact_among_passed": any(score_edit(cells, row).exact for cells in passed),
                "kept": score.kept,
                "to_keep": score.to_keep,
                "damaged": list(score.damaged),
                "seconds": round(result.seconds, 3) if result is not None else 0.0,
                "timed_out": result is not None and result.timed_out,
                "answer": result.best.text if result is not None and result.best else None,
                "target": row["output"],
                "why_none": (result.why_none() or None) if result is not None else refused,
            }
            f.write(json.dumps(record) + "\n")
            f.flush()
            done[row["edit_id"]] = record
            if bar is not None:
                bar.update(1)
    if bar is not None:
        bar.close()
    records = [done[r["edit_id"]] for r in rows]
    summary = {
        "model": str(loaded.folder),
        "data": str(data_dir),
        "split": options.split,
        "phrasing": options.phrasing,
        "decoding": options.decoding.to_dict(),
        **summarize_edits(records),
    }
    (out / "report.json").write_text(json.dumps(summary, indent=1) + "\n")
    lines = [f"# Edits of {data_dir} ({options.split}), model {loaded.folder}", "", *report_lines(summary), ""]
    (out / "report.md").write_text("\n".join(lines))
    return summary
