"""``csgpt convert STEP_OR_DIR... -o parts/``: STEP files to verified CSG parts, with a manifest."""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
from typing import Any

from csgpt.convert.convert import SURFACE_FILTERS, ConvertOptions

__all__ = ["add_parser", "add_convert_options", "options_from"]


def add_convert_options(p: argparse.ArgumentParser) -> None:
    defaults = ConvertOptions()
    p.add_argument("--min-cells", type=int, default=defaults.min_cells, help="fewest cells a part may have")
    p.add_argument("--max-cells", type=int, default=defaults.max_cells, help="most cells a part may have")
    p.add_argument(
        "--volume-tolerance",
        type=float,
        default=defaults.volume_tolerance,
        help="largest relative difference between the cells' volume and the CAD solid's",
    )
    p.add_argument("--time-limit", type=float, default=defaults.time_limit, help="seconds per file before a time-out")
    p.add_argument(
        "--surfaces",
        choices=SURFACE_FILTERS,
        default=defaults.surfaces,
        help="faces a part may have: aligned (the paper's: axis-aligned planes, axis-parallel cylinders) "
        "or planes (tilted planes too, as chamfers make, with axis-parallel cylinders)",
    )
    p.add_argument("--workers", type=int, default=2, help="worker processes (local executor)")
    p.add_argument("--executor", choices=("local", "ray"), default="local", help="where the per-file work runs")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def options_from(args: argparse.Namespace) -> ConvertOptions:
    options = ConvertOptions(args.min_cells, args.max_cells, args.volume_tolerance, args.time_limit, args.surfaces)
    problems = options.problems()
    if problems:  # the options' field names, spelled as the flags
        fields = re.compile(r"\b(" + "|".join(f.name for f in dataclasses.fields(ConvertOptions)) + r")\b")
        flags = [fields.sub(lambda m: "--" + m.group(1).replace("_", "-"), p) for p in problems]
        raise SystemExit("csgpt: " + "; ".join(flags))
    return options


def add_parser(sub: Any) -> None:
    p = sub.add_parser("convert", help="convert STEP files into verified CSG parts (GEOUNED)")
    p.add_argument("inputs", nargs="+", help="STEP files or folders of them")
    p.add_argument("-o", "--output", required=True, help="folder for the parts and manifest.jsonl")
    add_convert_options(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from csgpt.convert.runner import convert_all

    options = options_from(args)
    summary = convert_all(args.inputs, args.output, options, args.workers, args.executor, not args.no_progress)
    for problem in summary.problems:
        print(f"csgpt convert: {problem}", file=sys.stderr)
    rejected = ", ".join(f"{k} {v}" for k, v in sorted(summary.rejected.items())) or "none"
    print(
        f"converted {summary.converted}, rejected {sum(summary.rejected.values())} ({rejected}), "
        f"already done {summary.skipped}; {summary.seconds:.1f} s; manifest: {args.output}/manifest.jsonl"
    )
    return 0
