"""How fast `csgpt convert` is, against GEOUNED alone on the same files.

Runs GEOUNED in one process over the files (the baseline), then `convert_all` with 2 workers
(GEOUNED plus reading, checking and writing), several times each, and prints the median parts
per second of both, their ratio, and the converter's own share of its per-file time (everything
beyond GEOUNED, from the manifest's timings).

    python bench/convert_speed.py [--files N] [--runs R] [FOLDER_OR_FILES...]

Default files: the first N MFCAD parts of ../shared/data (real parts, planes only).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from csgpt.convert.convert import ConvertOptions
from csgpt.convert.geouned_run import run_geouned
from csgpt.convert.runner import convert_all, read_manifest, step_files

DEFAULT = Path(__file__).resolve().parents[2] / "shared" / "data" / "mfcad-aligned"


def geouned_alone(files: list[Path]) -> float:
    start = time.perf_counter()
    for f in files:
        run_geouned(f)
    return time.perf_counter() - start


def converter(files: list[Path], workers: int) -> tuple[float, float]:
    """Wall time of a whole run, and the converter's own share of the per-file time."""
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        convert_all(files, out, ConvertOptions(max_cells=100), workers=workers, progress=False)
        wall = time.perf_counter() - start
        records = read_manifest(out)
    total = sum(r["seconds"] for r in records)
    geouned = sum(r["geouned_seconds"] for r in records)
    return wall, (total - geouned) / total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("inputs", nargs="*", default=[str(DEFAULT)])
    parser.add_argument("--files", type=int, default=16)
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    files = step_files(args.inputs)[: args.files]
    baseline = [geouned_alone(files) for _ in range(args.runs)]
    runs = [converter(files, workers=2) for _ in range(args.runs)]
    base_rate = len(files) / statistics.median(baseline)
    rate = len(files) / statistics.median(w for w, _ in runs)
    overhead = statistics.median(o for _, o in runs)
    print(f"{len(files)} files, {args.runs} runs each (medians)")
    print(f"  GEOUNED alone, one process:      {base_rate:6.2f} parts/s")
    print(f"  csgpt convert, 2 workers:        {rate:6.2f} parts/s")
    print(f"  ratio (convert / GEOUNED alone): {rate / base_rate:6.2f}x")
    print(f"  converter's own share of per-file time (beyond GEOUNED): {100 * overhead:.1f}%")


if __name__ == "__main__":
    main()
