"""How fast `csgpt synth` writes parts, and what the converter makes of them.

1. Speed: writes ``--small`` parts ``--runs`` times (fresh folders, all workers) and takes the
   median parts per second; projects the time for ``--n`` parts against the 20-minute target;
   then writes ``--real`` parts once and times that run.
2. Cells: converts the first ``--sample`` parts of the real run with `csgpt convert`'s defaults
   (2..10 cells kept), builds the dataset (duplicates removed), and prints the parts by number of
   cells, the duplicates' share, the rejections by reason and the families by cell count;
   ``parts_by_cells.png`` (the paper's Figure 4) is written beside the numbers.

    python bench/synth_speed.py [--n 10000] [--small 200] [--runs 3] [--real 1000] [--sample 1000]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path

from csgpt.convert.runner import convert_all, read_manifest
from csgpt.dataset.build import DatasetOptions, build_dataset
from csgpt.dataset.stats import write_cell_count_figure
from csgpt.synth.generate import read_manifest as read_synth_manifest
from csgpt.synth.generate import synthesize

TARGET_S = 20 * 60.0
TARGET_N = 10_000
MAX_DUPLICATES = 0.05


def speed(args: argparse.Namespace, work: Path) -> Path:
    rates = []
    for run in range(args.runs):
        folder = work / f"speed-{run}"
        summary = synthesize(args.small, folder, seed=1000 + run, workers=args.workers, progress=False)
        rates.append(summary.written / summary.seconds)
        shutil.rmtree(folder)
    rate = statistics.median(rates)
    verdict = "met" if TARGET_N / rate < TARGET_S else "MISSED"
    print(
        f"writing: median {rate:.1f} parts/s over {args.runs} runs of {args.small} "
        f"({args.workers} workers, started per run)"
    )
    print(f"projected: {args.n} parts in {args.n / rate / 60:.1f} min; target {TARGET_N} in under 20 min: {verdict}")

    real = work / "steps"
    summary = synthesize(args.real, real, seed=args.seed, workers=args.workers, progress=True)
    rate = summary.written / summary.seconds
    print(f"real run: {summary.written} parts in {summary.seconds:.1f} s ({rate:.1f} parts/s, {args.workers} workers)")
    print(f"impossible draws refused on the way: {summary.refused}; parts failed: {summary.failed or 'none'}")
    return real


def cells(args: argparse.Namespace, steps: Path, work: Path) -> None:
    sample = sorted(steps.glob("synth-*.step"))[: args.sample]
    converted = convert_all(sample, work / "parts", workers=args.workers, progress=True)
    data = build_dataset(work / "parts", work / "data", DatasetOptions(variant="none", workers=args.workers), False)
    counts = {k: data.cell_counts.get(k, 0) for k in range(2, 11)}
    write_cell_count_figure(counts, args.figure, title="Synthetic parts by number of cells")

    total = sum(counts.values())
    print(f"\nconverted {converted.converted} of {len(sample)} ({converted.seconds:.0f} s); rejected by reason:")
    for reason, k in sorted(converted.rejected.items(), key=lambda kv: -kv[1]):
        print(f"  {reason:<16}{k:>6}  {100 * k / len(sample):5.1f}%")
    if not converted.rejected:
        print("  none")
    share = data.duplicates / max(converted.converted, 1)
    verdict = "met" if share <= MAX_DUPLICATES else "MISSED"
    print(
        f"duplicates removed: {data.duplicates} of {converted.converted} ({100 * share:.1f}%; target <= 5%): {verdict}"
    )
    print(f"parts kept: {total}; by number of cells (figure: {args.figure}):")
    for k, v in counts.items():
        print(f"  {k:>2} cells {v:>6}  {100 * v / max(total, 1):5.1f}%  {'#' * round(60 * v / max(total, 1))}")
    missing = [k for k, v in counts.items() if v == 0]
    print(f"every count from 2 to 10: {'met' if not missing else f'MISSED (none with {missing})'}")

    family = {r["file"]: r["family"] for r in read_synth_manifest(steps)}
    table: defaultdict[str, Counter[str]] = defaultdict(Counter)
    for r in read_manifest(work / "parts"):
        key = str(r["cells"]) if r["status"] == "converted" else f"{r['reason']}({r['cells']})"
        table[family[Path(r["source"]).name]][key] += 1
    print("\nfamilies by cells (converter's view, before duplicates are removed):")
    for name, row in sorted(table.items()):
        cells_text = ", ".join(f"{k}: {v}" for k, v in sorted(row.items(), key=lambda kv: (len(kv[0]), kv[0])))
        print(f"  {name:<14}{sum(row.values()):>5}  {cells_text}")
    summary = {"cell_counts": counts, "duplicates": data.duplicates, "converted": converted.converted}
    summary |= {"rejected": converted.rejected, "sample": len(sample)}
    args.figure.with_suffix(".json").write_text(json.dumps(summary, indent=1) + "\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=TARGET_N, help="parts to project the writing time for")
    parser.add_argument("--small", type=int, default=200, help="parts per timed run")
    parser.add_argument("--runs", type=int, default=3, help="timed runs (the median counts)")
    parser.add_argument("--real", type=int, default=1000, help="parts of the one real run")
    parser.add_argument("--sample", type=int, default=1000, help="parts of the real run to convert")
    parser.add_argument("--seed", type=int, default=0, help="seed of the real run")
    parser.add_argument("--workers", type=int, default=2, help="worker processes")
    parser.add_argument("--work", type=Path, help="folder to keep the parts in (default: a temporary one)")
    parser.add_argument("--figure", type=Path, default=Path("synth_parts_by_cells.png"), help="the PNG to write")
    args = parser.parse_args()
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="csgpt-synth-bench-") as tmp:
        work = args.work or Path(tmp)
        steps = speed(args, work)
        if args.sample:
            cells(args, steps, work)
    print(f"\nbenchmark took {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
