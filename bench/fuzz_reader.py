"""A long fuzzing run of the script reader and the checks (``make test`` runs a few hundred cases).

Every fuzzed script (see ``tests/script/fuzz.py``) must be read or refused with a ScriptError and
its place, and a script that is read must be checked or refused with a CsgptError; anything else
is a failure and stops the run with the text that caused it. Prints how many were refused,
checked and not checkable, and the slowest case.

    python bench/fuzz_reader.py [--cases 20000] [--seed 0]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

from hypothesis import HealthCheck, given, seed, settings

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.script.fuzz import fuzzed_scripts, read_and_check  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    seen: Counter[str] = Counter()
    slowest = (0.0, "")

    @seed(args.seed)
    @settings(max_examples=args.cases, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(fuzzed_scripts())
    def run(text: str) -> None:
        nonlocal slowest
        start = time.process_time()
        seen[read_and_check(text)] += 1
        took = time.process_time() - start
        if took > slowest[0]:
            slowest = (took, text)

    start = time.perf_counter()
    run()
    print(f"{sum(seen.values())} cases in {time.perf_counter() - start:.0f} s: {dict(seen)}")
    print(f"slowest case: {slowest[0]:.2f} s CPU, {len(slowest[1])} characters")


if __name__ == "__main__":
    main()
