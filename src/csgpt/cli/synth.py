"""``csgpt synth -n N -o steps/ --seed S [--edits]``: synthetic mechanical parts (or edit triples) as STEP files."""

from __future__ import annotations

import argparse
from typing import Any

__all__ = ["add_parser", "run"]


def add_parser(sub: Any) -> None:
    from csgpt.synth.families import FAMILIES

    p = sub.add_parser(
        "synth",
        help="write STEP files of parametric mechanical parts (boxes and cylinders)",
        description=f"Families: {', '.join(FAMILIES)}. The same -n and --seed give the same files; "
        "a stopped run started again keeps what its manifest holds.",
    )
    p.add_argument("-n", "--count", type=int, required=True, help="how many parts to write")
    p.add_argument("-o", "--output", required=True, help="folder for the STEP files and synth_manifest.jsonl")
    p.add_argument("--seed", type=int, default=0, help="seed of every random choice")
    p.add_argument("--workers", type=int, default=2, help="worker processes")
    p.add_argument(
        "--edits",
        action="store_true",
        help="write N edit triples instead: a part, an instruction (several phrasings) and the part after the "
        "edit, as edit-I-before.step and edit-I-after.step with edits.jsonl",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from csgpt.synth.generate import MANIFEST, synthesize

    problems = []
    if args.count < 0:
        problems.append("-n must be at least 0")
    if args.workers < 1:
        problems.append("--workers must be at least 1")
    if args.seed < 0:
        problems.append("--seed must be at least 0")
    if problems:
        raise SystemExit("csgpt synth: " + "; ".join(problems))
    if args.edits:
        return _run_edits(args)
    summary = synthesize(args.count, args.output, args.seed, args.workers, not args.no_progress)
    failed = ", ".join(f"{reason} ({k})" for reason, k in sorted(summary.failed.items())) or "none"
    families = ", ".join(f"{name} {k}" for name, k in summary.families.items())
    print(
        f"wrote {summary.written} parts ({families}), kept {summary.kept} from an earlier run, failed: {failed}; "
        f"{summary.refused} impossible draws refused; {summary.seconds:.1f} s; manifest: {args.output}/{MANIFEST}"
    )
    return 1 if summary.failed else 0


def _run_edits(args: argparse.Namespace) -> int:
    from csgpt.synth.edit_corpus import EDITS_MANIFEST, synthesize_edits

    summary = synthesize_edits(args.count, args.output, args.seed, args.workers, not args.no_progress)
    failed = ", ".join(f"{reason} ({k})" for reason, k in sorted(summary.failed.items())) or "none"
    kinds = ", ".join(f"{name} {k}" for name, k in summary.kinds.items())
    print(
        f"wrote {summary.written} edit triples ({kinds}), kept {summary.kept} from an earlier run, failed: {failed}; "
        f"{summary.seconds:.1f} s; manifest: {args.output}/{EDITS_MANIFEST}"
    )
    return 1 if summary.failed else 0
