"""``csgpt dataset PARTS -o DATA``: training pairs from converted parts; ``csgpt build`` does both stages."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from csgpt.cli.convert import add_convert_options, options_from
from csgpt.dataset.build import DatasetOptions
from csgpt.dataset.orderings import VARIANTS
from csgpt.dataset.sources import KNOWN_SOURCES, parse_sources

__all__ = ["add_parser"]


def _add_dataset_options(p: argparse.ArgumentParser) -> None:
    d = DatasetOptions()
    p.add_argument("--variant", choices=VARIANTS, default=d.variant, help="the paper's augmentation (Table 1)")
    p.add_argument("--max-orderings", type=int, default=d.max_orderings, help="most orderings per part")
    p.add_argument("--seed", type=int, default=d.seed, help="seed of every random choice")
    p.add_argument("--test-percent", type=int, default=d.test_percent, help="share of parts in the test split")
    p.add_argument("--shard-rows", type=int, default=d.shard_rows, help="rows per Parquet shard")
    p.add_argument(
        "--subparts",
        type=int,
        default=d.subparts,
        help="sub-parts (connected sets of cells) drawn from each part of more than --subpart-max-cells cells, "
        "which then stands for the part (0: parts are used whole)",
    )
    p.add_argument("--subpart-min-cells", type=int, default=d.subpart_min_cells, help="fewest cells of a sub-part")
    p.add_argument("--subpart-max-cells", type=int, default=d.subpart_max_cells, help="most cells of a sub-part")


def _dataset_options(args: argparse.Namespace, workers: int) -> DatasetOptions:
    return DatasetOptions(
        args.variant,
        args.max_orderings,
        args.seed,
        args.test_percent,
        args.shard_rows,
        workers,
        args.subparts,
        args.subpart_min_cells,
        args.subpart_max_cells,
    )


def _print(summary: Any, output: str) -> None:
    rows = ", ".join(f"{k} {v}" for k, v in summary.rows.items())
    print(
        f"{summary.parts} parts ({summary.subparts} of them sub-parts; {summary.duplicates} duplicates removed, "
        f"{summary.disconnected} disconnected, {summary.skipped} bad parts skipped: dataset.json says why); "
        f"pairs: {rows}; cells per part: {summary.cell_counts}; written to {output} "
        f"(dataset.json, parts_by_cells.png, parts_by_cells_heldout.png)"
    )
    if len(summary.sources) > 1 or summary.subparts:
        for name, s in summary.sources.items():
            print(
                f"  {name} ({s['kind']}, weight {s['weight']:g}): {s['parts']} parts, {s['subparts']} sub-parts; "
                f"pairs train {s['pairs']['train']} (written {s['train_rows']}), test {s['pairs']['test']}"
            )


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "dataset",
        help="build training pairs (Parquet) from converted parts",
        description="Sources are folders written by `csgpt convert`, each NAME=DIR (known names: "
        f"{', '.join(KNOWN_SOURCES)}) or one plain DIR; duplicates are removed over all of them, the first in the "
        "order given kept.",
    )
    p.add_argument("parts", nargs="+", metavar="[NAME=]DIR", help="folders written by `csgpt convert`")
    p.add_argument(
        "--weight",
        action="append",
        default=[],
        metavar="NAME=W",
        help="write each train pair of source NAME W times on average (default 1; test pairs are never weighted)",
    )
    p.add_argument(
        "--licence",
        action="append",
        default=[],
        metavar="NAME=TEXT",
        help="the licence of source NAME (needed for a name that is not a known source)",
    )
    p.add_argument("-o", "--output", required=True, help="folder for the Parquet shards and dataset.json")
    p.add_argument(
        "--edits",
        metavar="EDITS_JSONL",
        help="write edit rows instead (part before, instruction, part after, cells kept) of the triples in this "
        "manifest of `csgpt synth --edits`, from their parts converted into the one DIR; edits.json says what "
        "was left out and why (uses --test-percent only)",
    )
    p.add_argument(
        "--removals",
        action="store_true",
        help="write edit rows instead of removing one feature's cell from each part of each DIR or NAME=DIR (real "
        "parts too): every cell touching one other cell alone, but the largest, named by the offline describer; "
        "into the same -o folder as --edits, its shards and removals.json sit beside those of the triples",
    )
    p.add_argument(
        "--holes",
        action="store_true",
        help="write edit rows instead of each part's holes and pins (axis-aligned cylinders) made wider or "
        "narrower or moved, each change checked; into the same -o folder, as holes.json and its shards",
    )
    p.add_argument(
        "--removal-max-cells",
        type=int,
        metavar="N",
        help="with --removals or --holes: leave out parts of more than N cells",
    )
    p.add_argument(
        "--removals-per-part",
        type=int,
        metavar="N",
        help="with --removals or --holes: at most N edits of one part",
    )
    p.add_argument("--workers", type=int, default=2, help="processes for the per-part work")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_dataset_options(p)
    p.set_defaults(run=run_dataset)

    b = sub.add_parser("build", help="convert STEP files and build the dataset (convert + dataset)")
    b.add_argument("inputs", nargs="+", help="STEP files or folders of them")
    b.add_argument("-o", "--output", required=True, help="folder for the dataset; the parts go to OUTPUT/parts")
    add_convert_options(b)
    _add_dataset_options(b)
    b.set_defaults(run=run_build)


def run_dataset(args: argparse.Namespace) -> int:
    from csgpt.dataset.build import build_dataset

    if args.edits or args.removals or args.holes:
        return _run_edits(args)
    sources = parse_sources(args.parts, args.weight, args.licence)
    summary = build_dataset(sources, args.output, _dataset_options(args, args.workers), not args.no_progress)
    _print(summary, args.output)
    return 0


def _run_edits(args: argparse.Namespace) -> int:
    from csgpt.dataset.edits import EditRows, write_edit_dataset, write_edit_rows

    if bool(args.edits) + args.removals + args.holes > 1:
        raise SystemExit(
            "csgpt dataset: give one of --edits, --removals and --holes (each may write into the same -o DIR)"
        )
    if args.edits:
        if len(args.parts) != 1 or "=" in args.parts[0]:
            raise SystemExit("csgpt dataset --edits: give the one DIR the triples were converted into")
        summary = write_edit_dataset(args.parts[0], args.edits, args.output, args.test_percent)
    else:
        from csgpt.annotate.describe import describe
        from csgpt.dataset.holes import hole_rows
        from csgpt.dataset.removals import removal_rows

        rows: dict[str, list[dict[str, object]]] = {"train": [], "test": []}
        failed: list[dict[str, object]] = []
        for spec in args.parts:
            name, _, folder = spec.rpartition("=")
            options = {
                "source": name or "part",
                "max_cells": args.removal_max_cells,
                "per_part": args.removals_per_part,
            }
            if args.holes:
                built = hole_rows(folder, args.test_percent, **options)
            else:
                built = removal_rows(folder, describe, args.test_percent, **options)
            for split, found in built.rows.items():
                rows[split].extend(found)
            failed.extend(built.failed)
        kind = "holes" if args.holes else "removals"
        about = {
            "parts": args.parts,
            kind: True,
            "test_percent": args.test_percent,
            "max_cells": args.removal_max_cells,
            "per_part": args.removals_per_part,
        }
        summary = write_edit_rows(EditRows(rows, failed), args.output, about, name=kind)
    rows_said = ", ".join(
        f"{k} {v} ({summary.changes.get(k, 0)} answered by a change)" for k, v in summary.rows.items()
    )
    failed_said = ", ".join(f"{k} {v}" for k, v in summary.failed.items()) or "none"
    cells = sum(k["before_cells"] for k in summary.kept.values())
    kept = sum(k["kept"] for k in summary.kept.values())
    record = "edits.json" if args.edits else "holes.json" if args.holes else "removals.json"
    print(
        f"edit rows: {rows_said}; left out: {failed_said} ({record} says why); before cells kept unchanged: {kept} "
        f"of {cells}; written to {args.output}"
    )
    return 0


def run_build(args: argparse.Namespace) -> int:
    from csgpt.convert.runner import convert_all
    from csgpt.dataset.build import build_dataset

    parts = Path(args.output) / "parts"
    converted = convert_all(args.inputs, parts, options_from(args), args.workers, args.executor, not args.no_progress)
    for problem in converted.problems:
        print(f"csgpt build: {problem}", file=sys.stderr)
    rejected = ", ".join(f"{k} {v}" for k, v in sorted(converted.rejected.items())) or "none"
    print(f"converted {converted.converted}, rejected {sum(converted.rejected.values())} ({rejected})")
    summary = build_dataset(parts, args.output, _dataset_options(args, args.workers), not args.no_progress)
    _print(summary, args.output)
    return 0
