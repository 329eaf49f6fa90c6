"""Complete again the pairs an evaluation got no completion for, allowing other redraws: how many now get one.

    python bench/redraws.py EVALUATION_DIR --redraws 144 [--model DIR]

EVALUATION_DIR is a folder ``csgpt evaluate`` wrote. Its ``run.json`` gives the data, the sample
(split, sources, limit, seed) and the model; every pair of that sample whose record says no
candidate passed is completed again with the evaluation's own seed for it (``seed + index``) and
its settings, ``--redraws`` alone changed, so the difference is the redraws' alone. It prints
each pair (passed or not, seconds, cells drawn again over all candidates) and the count. Run it
alone: another job on the cores makes the seconds meaningless.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from csgpt.complete import DecodingConfig, complete, load_model
from csgpt.evaluate.run import EvaluateOptions, pair_text, select_rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("evaluation", type=Path, help="a folder written by csgpt evaluate")
    parser.add_argument("--redraws", type=int, required=True)
    parser.add_argument("--model", help="the model (default: the evaluation's first)")
    args = parser.parse_args()
    run = json.loads((args.evaluation / "run.json").read_text())
    records = [json.loads(line) for line in (args.evaluation / "records.jsonl").read_text().splitlines()]
    tag, identity = next(iter(run["models"].items()))
    failed = {r["index"] for r in records if r["model"] == tag and not r["passed"]}
    settings = run["options"]
    decoding = DecodingConfig(**{**settings["decoding"], "redraws": args.redraws})
    options = EvaluateOptions(
        split=settings["split"], limit=settings["limit"], sources=settings.get("sources"), decoding=decoding
    )
    loaded = load_model(args.model or identity["folder"])
    passed = 0
    for index, row in select_rows(Path(run["data"]), options):
        if index not in failed:
            continue
        text = pair_text(row, loaded)
        start = time.perf_counter()
        config = decoding.with_changes(seed=decoding.seed + index)
        result = complete(row["input"], text=text, model=loaded, config=config)
        passed += result.best is not None
        print(
            f"pair {index} ({row.get('source')}): {'passed' if result.best else 'none passed'}, "
            f"{time.perf_counter() - start:.1f} s, {result.redraws} cells drawn again",
            flush=True,
        )
    print(
        f"{passed} of {len(failed)} pairs without a completion at {settings['decoding']['redraws']} redraws "
        f"got one at {args.redraws}"
    )


if __name__ == "__main__":
    main()
