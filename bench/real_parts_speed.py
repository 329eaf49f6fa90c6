"""Time the build of the real-part source folders (scripts/build_real_parts.py), per source.

    python bench/real_parts_speed.py [--sample 40] [--seed 0] [--sources mfcad abc-large kicad]
        [--surfaces aligned|planes] [--workers 1] [-o build/real-parts-bench]
    python bench/real_parts_speed.py --report build/real-parts/kicad   # the numbers of a build already made
    python bench/real_parts_speed.py --screen --sources kicad   # the STEP-text screen alone, on every file

Each source's files (a seeded random sample of ``--sample`` of them; 0: all) are converted as
the build converts them, into ``<out>/<source>-<sample>-<seed>-<surfaces>/`` (resumed where
a run stopped). For each source it prints the files, how many converted and how many were
rejected by reason (and how many of those from the STEP file's text, before the CAD kernel read
them), the cells per converted part, the median and mean seconds per rejected file (screened
from the text, or read by the kernel) and per converted file, and the wall time of the run, with the
whole source's time estimated from the sample's files' seconds (divided by the workers).
``--json FILE`` writes the same numbers.

``--screen`` converts, in this process, only the files that the STEP-text screen rejects (each
one's ``convert_one`` time: hashing, reading the text, the record), counts by kind what it
rejects, and leaves the rest (the kernel's and GEOUNED's work) undone: the cost of rejection on a
whole source, under both surface filters.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from build_real_parts import source_folder  # noqa: E402

from csgpt.convert.convert import SURFACE_FILTERS  # noqa: E402
from csgpt.convert.runner import read_manifest, step_files  # noqa: E402
from csgpt.convert.sources import REAL_SOURCES, build_source  # noqa: E402


def _seconds(values: list[float]) -> dict[str, float | int]:
    if not values:
        return {"files": 0}
    return {
        "files": len(values),
        "median_s": round(statistics.median(values), 4),
        "mean_s": round(statistics.fmean(values), 4),
        "max_s": round(max(values), 3),
        "total_s": round(sum(values), 1),
    }


def summarize(folder: Path) -> dict[str, Any]:
    """The numbers of a folder of parts, from its manifest."""
    records = read_manifest(folder)
    converted = [r for r in records if r["status"] == "converted"]
    rejected = [r for r in records if r["status"] != "converted"]
    screened = [r for r in rejected if r.get("screened")]
    kernel = [r for r in rejected if not r.get("screened")]
    unsupported = Counter(
        kind for r in rejected if r["reason"] == "unsupported_surface" for kind in r["detail"].split(", ")
    )
    return {
        "files": len(records),
        "converted": len(converted),
        "rejected": dict(sorted(Counter(r["reason"] for r in rejected).items())),
        "rejected_from_text": len(screened),
        "unsupported_kinds": dict(unsupported.most_common()),
        "cells": dict(sorted(Counter(r["cells"] for r in converted).items())),
        "seconds_rejected_from_text": _seconds([r["seconds"] for r in screened]),
        "seconds_rejected_after_kernel": _seconds([r["seconds"] for r in kernel]),
        "seconds_converted": _seconds([r["seconds"] for r in converted]),
    }


def screen(name: str, files: list[Path], out: Path) -> dict[str, Any]:
    """The STEP-text screen over every file of a source, under each surface filter."""
    from csgpt.convert.convert import ConvertOptions, convert_one
    from csgpt.convert.step_text import scan_step

    numbers: dict[str, Any] = {"files": len(files)}
    for surfaces in SURFACE_FILTERS:
        options = ConvertOptions(surfaces=surfaces)
        seconds, kinds, left = [], Counter(), 0
        start = time.perf_counter()
        for path in files:
            text = scan_step(path)
            if text is None or not text.unsupported(surfaces):
                left += 1
                continue
            record = convert_one(path, out, options)
            assert record.screened, record  # a file the text rejects never reaches the kernel
            seconds.append(record.seconds)
            kinds.update(record.detail.split(", "))
        numbers[surfaces] = {
            "rejected_from_text": len(seconds),
            "left_to_the_kernel": left,
            "files_with_each_kind": dict(kinds.most_common()),
            "seconds_per_rejected_file": _seconds(seconds),
            "wall_s_with_the_screen_of_kept_files": round(time.perf_counter() - start, 1),
        }
        print(f"{name} --surfaces {surfaces}: {numbers[surfaces]}")
    return numbers


def _print(name: str, numbers: dict[str, Any]) -> None:
    print(f"{name}: {numbers['files']} files, converted {numbers['converted']}, rejected {numbers['rejected']}")
    print(f"  rejected from the STEP text {numbers['rejected_from_text']}")
    print(f"  files with each unsupported kind {numbers['unsupported_kinds']}")
    print(f"  cells of converted parts {numbers['cells']}")
    for key in ("seconds_rejected_from_text", "seconds_rejected_after_kernel", "seconds_converted"):
        print(f"  {key}: {numbers[key]}")
    if "wall_s" in numbers:
        print(f"  wall {numbers['wall_s']} s (this run) for {numbers['sampled']} of {numbers['source_files']} files; "
              f"whole source estimated {numbers['estimated_whole_s']} s from the files' seconds")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sample", type=int, default=40, help="files per source, drawn with the seed (0: all)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--sources", nargs="+", choices=list(REAL_SOURCES), default=list(REAL_SOURCES))
    p.add_argument("--surfaces", choices=SURFACE_FILTERS, default=None)
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("-o", "--output", type=Path, default=ROOT / "build" / "real-parts-bench")
    p.add_argument("--report", type=Path, nargs="+", default=None, help="only summarize these built folders")
    p.add_argument("--screen", action="store_true", help="only the STEP-text screen, on every file of each source")
    p.add_argument("--json", type=Path, default=None, help="write the numbers here too")
    args = p.parse_args(argv)

    results: dict[str, Any] = {}
    if args.report:
        for folder in args.report:
            results[str(folder)] = summarize(folder)
            _print(str(folder), results[str(folder)])
    elif args.screen:
        for name in args.sources:
            folder = source_folder(name, None)
            if folder.is_dir():
                results[name] = screen(name, step_files([folder]), args.output / f"{name}-screen")
    else:
        for name in args.sources:
            folder = source_folder(name, None)
            if not folder.is_dir():
                print(f"{name}: skipped, {folder} is absent ({REAL_SOURCES[name].install})", file=sys.stderr)
                continue
            files = step_files([folder])
            chosen = random.Random(args.seed).sample(files, args.sample) if 0 < args.sample < len(files) else files
            surfaces = args.surfaces or REAL_SOURCES[name].options.surfaces
            out = args.output / f"{name}-{len(chosen)}-{args.seed}-{surfaces}"
            sample = f"{len(chosen)} of {len(files)}, random.Random({args.seed}).sample of the sorted resolved paths"
            start = time.perf_counter()
            build_source(REAL_SOURCES[name], out, folder, surfaces, chosen, sample, args.workers, progress=False)
            wall = time.perf_counter() - start
            numbers = summarize(out)
            numbers |= {"sampled": len(chosen), "source_files": len(files), "wall_s": round(wall, 1)}
            # from the files' own seconds, so that a resumed run estimates from every file, not from its part
            spent = sum(r["seconds"] for r in read_manifest(out)) / max(1, args.workers)
            numbers["estimated_whole_s"] = round(spent * len(files) / len(chosen))
            results[name] = numbers
            _print(name, numbers)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
