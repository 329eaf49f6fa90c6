"""Which passed candidate to return: each ranking rule scored on the same sampled candidates.

    python bench/ranking.py --model DIR --data DIR [--source real] [--limit 40] [--seed 0]
        [-o build/ranking.jsonl]

Every pair of the sample is completed once (the default settings; pair ``i`` with seed
``seed + i``, as ``csgpt evaluate`` does), and every candidate that passed the checks is measured
against the ground truth. Each rule then picks one candidate per pair from the same pool, so the
rules differ in their choice alone, not in what was sampled:

* ``total``: the highest log-probability (the completion's choice until now);
* ``per_token``: the highest log-probability per token;
* ``per_cell``: the highest log-probability per cell;
* ``oracle``: the highest IoU with the ground truth (what a perfect rule could reach; not a rule).

It prints, for each rule, same cell count, same structure, mean IoU and mean text following
over all pairs (a pair without a passed candidate counts as 0). The candidates' measurements are
written to the JSONL file, one line per pair, so that other rules can be scored without sampling
again (``--rescore FILE``).
"""

from __future__ import annotations

import argparse
import json
import statistics
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from csgpt.complete import complete, load_model
from csgpt.evaluate.metrics import pair_metrics
from csgpt.evaluate.run import EvaluateOptions, pair_text, select_rows

Measured = dict[str, Any]
RULES: dict[str, Callable[[Measured], float]] = {
    "total": lambda c: c["log_prob"],
    "per_token": lambda c: c["log_prob"] / max(c["tokens"], 1),
    "per_cell": lambda c: c["log_prob"] / max(c["generated_cells"] or 0, 1),
    "oracle": lambda c: c["iou"] or 0.0,
}


def measure_pairs(model: str, data: Path, sources: Sequence[str] | None, limit: int, seed: int, out: Path) -> list:
    loaded = load_model(model)
    options = EvaluateOptions(limit=limit, sources=sources, seed=seed)
    pairs = []
    with out.open("w") as f:
        for index, row in select_rows(data, options):
            text = pair_text(row, loaded)
            result = complete(row["input"], text=text, model=loaded, seed=seed + index)
            passed = []
            for c in result.candidates:
                if c.passed:
                    m = pair_metrics(row["input"], row["output"], c.text, text=text or "")
                    follows = m["text_following"]["score"] if m.get("text_following") and text else None
                    passed.append(
                        {
                            "log_prob": c.log_prob,
                            "tokens": c.tokens,
                            "generated_cells": m["generated_cells"],
                            "same_cell_count": m["same_cell_count"],
                            "same_structure": m["same_structure"],
                            "iou": m["iou"],
                            "text_following": follows,
                        }
                    )
            pair = {"index": index, "source": row.get("source"), "passed": passed}
            f.write(json.dumps(pair) + "\n")
            f.flush()
            pairs.append(pair)
            print(f"pair {index} ({row.get('source')}): {len(passed)} passed", flush=True)
    return pairs


def score(pairs: Sequence[dict]) -> dict[str, dict[str, float]]:
    table = {}
    for name, rule in RULES.items():
        chosen = [max(p["passed"], key=rule) if p["passed"] else None for p in pairs]

        def mean(key: str, chosen: list = chosen) -> float:
            return statistics.fmean(float((c or {}).get(key) or 0.0) for c in chosen)

        table[name] = {k: round(mean(k), 3) for k in ("same_cell_count", "same_structure", "iou", "text_following")}
        table[name]["cells"] = round(mean("generated_cells"), 2)
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", help="a model folder")
    parser.add_argument("--data", type=Path, help="a dataset folder")
    parser.add_argument("--source", action="append", help="only these sources or kinds (real, mfcad...)")
    parser.add_argument("--limit", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("-o", "--output", type=Path, default=Path("build/ranking.jsonl"))
    parser.add_argument("--rescore", type=Path, help="score the rules on a file this script wrote; sample nothing")
    args = parser.parse_args()
    if args.rescore:
        pairs = [json.loads(line) for line in args.rescore.read_text().splitlines()]
    else:
        if not (args.model and args.data):
            parser.error("give --model and --data (or --rescore FILE)")
        args.output.parent.mkdir(parents=True, exist_ok=True)
        pairs = measure_pairs(args.model, args.data, args.source, args.limit, args.seed, args.output)
    print(f"{len(pairs)} pairs, {sum(bool(p['passed']) for p in pairs)} with a passed candidate")
    for name, row in score(pairs).items():
        print(f"{name:>10}: " + ", ".join(f"{k} {v}" for k, v in row.items()))


if __name__ == "__main__":
    main()
