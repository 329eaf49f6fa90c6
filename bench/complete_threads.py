"""What torch's threads cost a completion when other work shares the cores.

One completion (the shipped no-text model on an example part, fixed seed, the product's search)
is timed alone and beside a CPU-heavy process (a torch matrix-product loop on every core, as a
training run or a build beside the server), with torch's threads at the old setting (torch's
default, one per core) and at the new one (``DecodingConfig.threads``, 1). Runs are interleaved
so that machine noise weighs on every setting alike; the medians and the ratio beside / alone
of each setting come from the same run.

    python bench/complete_threads.py [--example stud_plate_base] [--runs 3] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HOG = """
import torch
torch.set_num_threads({threads})
a = torch.randn(512, 512)
while True:
    a = torch.tanh(a @ a)
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--example", default="stud_plate_base", help="a script of examples/ (without .py)")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--num-candidates", type=int, default=8)
    parser.add_argument("--json", help="also write the numbers here")
    args = parser.parse_args()

    import torch

    from csgpt.complete import complete, load_model

    cores = os.cpu_count() or 1
    old = torch.get_num_threads()  # torch's default: what a completion used before DecodingConfig.threads
    settings = {f"old (torch default, {old})": 0, "new (1)": 1}
    source = Path(__file__).resolve().parents[1] / "examples" / f"{args.example}.py"
    model = load_model(None)
    complete(source, model=model, num_candidates=1, max_new_tokens=32, time_limit=30)  # warm up

    def once(threads: int) -> tuple[float, int]:
        t = time.perf_counter()
        result = complete(source, model=model, num_candidates=args.num_candidates, threads=threads, time_limit=600)
        return time.perf_counter() - t, sum(c.tokens for c in result.candidates)

    times: dict[tuple[str, str], list[float]] = {}
    tokens: dict[tuple[str, str], list[int]] = {}
    for condition in ("alone", "beside"):
        hog = None
        if condition == "beside":
            hog = subprocess.Popen([sys.executable, "-c", HOG.format(threads=cores)])
            time.sleep(2)
        try:
            for _ in range(args.runs):
                for name, threads in settings.items():
                    seconds, n = once(threads)
                    times.setdefault((name, condition), []).append(seconds)
                    tokens.setdefault((name, condition), []).append(n)
                    print(f"{name:24s} {condition:6s} {seconds:7.2f} s ({n} tokens)", flush=True)
        finally:
            if hog is not None:
                hog.terminate()
                hog.wait()
    load = os.getloadavg()
    print(
        f"\n{args.example}, {args.num_candidates} candidates, {args.runs} runs each, {cores} cores; "
        f"load average at the end {load[0]:.1f}"
    )
    report = {}
    for name in settings:
        alone = statistics.median(times[name, "alone"])
        beside = statistics.median(times[name, "beside"])
        report[name] = {"alone_s": alone, "beside_s": beside, "ratio": beside / alone, "runs": times_of(times, name)}
        print(f"{name:24s} median alone {alone:7.2f} s, beside {beside:7.2f} s, ratio {beside / alone:5.2f}")
    new, old_name = "new (1)", next(iter(settings))
    print(f"beside the process, old / new: {report[old_name]['beside_s'] / report[new]['beside_s']:.2f}x")
    if args.json:
        Path(args.json).write_text(
            json.dumps({"settings": report, "tokens": {f"{k[0]} {k[1]}": v for k, v in tokens.items()}}, indent=1)
        )


def times_of(times: dict[tuple[str, str], list[float]], name: str) -> dict[str, list[float]]:
    return {condition: [round(t, 2) for t in times[name, condition]] for condition in ("alone", "beside")}


if __name__ == "__main__":
    main()
