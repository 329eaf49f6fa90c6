"""Two `csgpt evaluate` runs of the same pairs side by side: seconds, answers and metrics, pair by pair.

Run the same evaluation twice (the code or a setting changed in between, the same data, sample and
seeds), then compare: the seconds of each pair in both runs and their ratio (median over pairs,
since these machines are noisy and a pair's own difficulty cancels in its ratio), how many pairs
got the very same answer, and each metric's mean in both runs.

    python bench/compare_evaluations.py BEFORE_DIR AFTER_DIR [--model TAG]
    python bench/compare_evaluations.py RUN_DIR   # one run, also one stopped before its end (no report)
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

METRICS = ("passed", "syntax_logic", "surfaces_used", "same_cell_count", "same_structure", "iou")


def records(folder: Path, tag: str | None) -> dict[int, dict[str, Any]]:
    """The records of ``folder``'s run by pair index (of the model ``tag``, or of its only model)."""
    rows = [json.loads(line) for line in (folder / "records.jsonl").read_text().splitlines() if line.strip()]
    tags = sorted({r["model"] for r in rows})
    if tag is None and len(tags) > 1:
        raise SystemExit(f"{folder} holds several models ({', '.join(tags)}): name one with --model")
    return {r["index"]: r for r in rows if tag is None or r["model"] == tag}


def quantile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def mean(values: list[Any]) -> float | None:
    numbers = [float(v) for v in values if v is not None]
    return sum(numbers) / len(numbers) if numbers else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path, nargs="?", help="the second run (default: the first, for its own numbers)")
    parser.add_argument("--model", default=None, help="the model tag in both runs (default: their only one)")
    args = parser.parse_args()
    before = records(args.before, args.model)
    after = records(args.after, args.model) if args.after else before
    common = sorted(set(before) & set(after))
    if not common:
        raise SystemExit("the two runs share no pair")
    print(f"{len(common)} pairs in both runs ({len(before)} before, {len(after)} after)")
    b = [before[i]["seconds"] for i in common]
    a = [after[i]["seconds"] for i in common]
    for name, seconds in (("before", b), ("after", a)):
        print(
            f"  {name:6s} seconds: p50 {quantile(seconds, 0.5):.1f}, p95 {quantile(seconds, 0.95):.1f}, "
            f"max {max(seconds):.1f}, total {sum(seconds):.0f}"
        )
    ratios = [y / x for x, y in zip(b, a) if x > 0]
    print(f"  after / before per pair: median {statistics.median(ratios):.2f} (of {len(ratios)})")
    same = sum(before[i].get("generated") == after[i].get("generated") for i in common)
    print(f"  the same answer: {same} of {len(common)}")
    for metric in METRICS + ("text_following", "text_following_most_likely"):
        if metric == "text_following":
            values = [[(r[i].get(metric) or {}).get("score") for i in common] for r in (before, after)]
        else:
            values = [[r[i].get(metric) for i in common] for r in (before, after)]
        x, y = (mean(v) for v in values)
        if x is not None or y is not None:
            print(f"  {metric:16s} {x if x is None else round(x, 3)} -> {y if y is None else round(y, 3)}")


if __name__ == "__main__":
    main()
