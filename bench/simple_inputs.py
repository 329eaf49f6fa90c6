"""Complete the plain inputs of examples/simple/ (a box, an upright plate, a plate with a hole, a cylinder).

    python bench/simple_inputs.py [--model DIR] [--seeds 5] [--time-limit 60] [-o build/simple-inputs]
        [--json FILE] [INPUT.py ...]

Each input is completed once per seed with the CLI's settings (8 candidates, the default time
limit, the prompt fitted and the answer built on the faces). For each input it prints how many
seeds gave a completion that passed every check, the median and largest seconds, how many of
those stay within the footprint of the face they are built on (and how many of those are the
model's cells cut back to it), and the offline describer's note
of each passed completion (what a designer would see: "cylindrical boss on top", or a cluttered
list). The best completion of each seed is written to ``<out>/<input>-<seed>/`` with its picture.
Run it alone: another job on the cores makes the seconds meaningless.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

from csgpt.complete import DecodingConfig, complete, load_model, read_input, write_outputs
from csgpt.complete.footprint import stays
from picked_faces import reach_past

ROOT = Path(__file__).resolve().parents[1]
SIMPLE = sorted((ROOT / "examples" / "simple").glob("*.py"))


def run(inputs: list[Path], model: str | None, seeds: int, time_limit: float, out: Path) -> dict[str, dict]:
    loaded = load_model(model) if model else None
    results: dict[str, dict] = {}
    for path in inputs:
        seconds, notes, within, cut = [], [], 0, 0
        (face,) = read_input(path).reuse  # the face each is built on
        for seed in range(seeds):
            start = time.perf_counter()
            result = complete(path, model=loaded, seed=seed, time_limit=time_limit, fit=True, on_faces=True)
            seconds.append(time.perf_counter() - start)
            if result.best is not None:
                notes.append(result.note or "(the describer cannot read it)")
                within += stays(reach_past(result, face))
                cut += getattr(result.best, "trimmed", None) is not None  # the model's cells cut back to the face
                write_outputs(result, out / f"{path.stem}-{seed}", step=False)
        results[path.stem] = {
            "passed": len(notes),
            "seeds": seeds,
            "median_s": round(statistics.median(seconds), 2),
            "max_s": round(max(seconds), 2),
            "within_face": within,
            "cut_back": cut,
            "notes": notes,
        }
        r = results[path.stem]
        print(
            f"{path.stem}: {r['passed']}/{seeds} passed, {r['median_s']} s median, {r['max_s']} s max, "
            f"{within} within the face ({cut} cut back to it)"
        )
        for note in notes:
            print(f"    {note}")
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("inputs", nargs="*", type=Path, help="input scripts (default: examples/simple/*.py)")
    parser.add_argument("--model", help="a model folder (default: the shipped no-text model)")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--time-limit", type=float, default=DecodingConfig().time_limit)
    parser.add_argument("-o", "--output", type=Path, default=ROOT / "build" / "simple-inputs")
    parser.add_argument("--json", type=Path, help="write the numbers here too")
    args = parser.parse_args()
    results = run(args.inputs or SIMPLE, args.model, args.seeds, args.time_limit, args.output)
    if args.json:
        args.json.write_text(json.dumps(results, indent=1) + "\n")


if __name__ == "__main__":
    main()
