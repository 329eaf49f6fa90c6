"""Completion speed: latency p50/p90, candidates per second, and what the grammar costs.

For each of ``--pairs`` inputs of a dataset's test split, ``csgpt.complete.complete`` runs as the
product runs it (grammar, each cell checked as it is written and drawn again when rejected, up to
``--redraws``): its wall time (sampling and checks) is the latency. Then twice more sampling whole
candidates (one batch, as the paper samples), the same model, seed and settings, under the grammar
and without it; the grammar's cost is the
ratio of sampling seconds per decoding step of the batch (a step makes one token of every
candidate still running), constrained over unconstrained, taken pair by pair (the two runs of a
pair are made one after the other, so machine noise weighs on both) and summarised by its median
(target: at most 1.3). Per step, because an unconstrained model writes texts of other lengths.

    python bench/complete_speed.py DATA [--model DIR] [--pairs 20] [--num-candidates 8] [--threads 2]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path
from typing import Any

RATIO_TARGET = 1.3


def quantile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def timed(
    source: str, model: Any, constrained: bool, args: argparse.Namespace, stepwise: bool
) -> tuple[float, float, int, Any]:
    """Wall seconds of the completion, seconds of its sampling, its decoding steps, and the result.

    A batch decodes until its longest candidate ends, so the steps are the longest candidate's tokens.
    """
    from csgpt.complete import complete

    t = time.perf_counter()
    result = complete(
        source,
        model=model,
        num_candidates=args.num_candidates,
        max_new_tokens=args.max_new_tokens,
        temperature=args.temperature,
        seed=args.seed,
        constrained=constrained,
        stepwise=stepwise,
        redraws=args.redraws,
    )
    wall = time.perf_counter() - t
    return wall, result.timings["sampling"], max(c.tokens for c in result.candidates), result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("data", help="a dataset folder (csgpt dataset/build output)")
    parser.add_argument("--model", help="model folder (default: the shipped no-text model)")
    parser.add_argument("--pairs", type=int, default=20)
    parser.add_argument("--num-candidates", type=int, default=8)
    parser.add_argument("--max-new-tokens", type=int, default=768)
    parser.add_argument("--temperature", type=float, default=0.8)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--redraws", type=int, default=48, help="cells a candidate may draw again (latency runs)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--json", help="also write the numbers here")
    args = parser.parse_args()

    import torch

    from csgpt.complete import load_model
    from csgpt.dataset.build import iter_rows

    torch.set_num_threads(args.threads)
    model = load_model(args.model)
    rows = list(iter_rows(Path(args.data), "test"))
    step = max(1, len(rows) // args.pairs)
    rows = rows[::step][: args.pairs]
    timed(rows[0]["input"], model, True, args, False)  # warm-up: first-call costs stay out of the numbers
    latency, ratios, per_second, passed = [], [], [], 0
    for i, row in enumerate(rows):
        wall, _, _, result = timed(row["input"], model, True, args, True)
        _, sampling, tokens, _ = timed(row["input"], model, True, args, False)
        _, free_sampling, free_tokens, _ = timed(row["input"], model, False, args, False)
        latency.append(wall)
        per_second.append(len(result.candidates) / wall)
        ratios.append((sampling / tokens) / (free_sampling / free_tokens))
        passed += result.best is not None
        print(f"pair {i + 1}/{len(rows)}: {wall:.2f} s, grammar cost per step x{ratios[-1]:.2f}", flush=True)
    numbers = {
        "model": str(model.folder),
        "pairs": len(rows),
        "num_candidates": args.num_candidates,
        "threads": args.threads,
        "redraws": args.redraws,
        "latency_p50_s": quantile(latency, 0.5),
        "latency_p90_s": quantile(latency, 0.9),
        "candidates_per_second": statistics.median(per_second),
        "grammar_cost_ratio_median": statistics.median(ratios),
        "grammar_cost_ratio_range": [min(ratios), max(ratios)],
        "passed": passed,
    }
    print(json.dumps(numbers, indent=1))
    verdict = "met" if numbers["grammar_cost_ratio_median"] <= RATIO_TARGET else "NOT met"
    ratio = numbers["grammar_cost_ratio_median"]
    print(f"grammar cost x{ratio:.2f} per decoding step (target <= {RATIO_TARGET}: {verdict})")
    if args.json:
        Path(args.json).write_text(json.dumps(numbers, indent=1) + "\n")


if __name__ == "__main__":
    main()
