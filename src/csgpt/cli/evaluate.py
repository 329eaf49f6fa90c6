"""``csgpt evaluate --model DIR --data DATA [--split test] -o report/``: the paper's metrics, tables and figures."""

from __future__ import annotations

import argparse
from typing import Any

from csgpt.cli.flags import add_config_flags, given_fields
from csgpt.complete.settings import DecodingConfig

__all__ = ["add_parser"]


def add_parser(sub: Any) -> None:
    from csgpt.evaluate.run import TEXT_PHRASINGS, EvaluateOptions

    d = EvaluateOptions()
    p = sub.add_parser(
        "evaluate",
        help="complete every pair of a split and write the paper's tables and figures",
        description="Writes OUT/report.md, report.json, Figure 5 and 6 (PNG and CSV) and records.jsonl "
        "(one line per pair; a stopped run given the same command continues).",
    )
    p.add_argument(
        "--task",
        choices=("complete", "edit"),
        default="complete",
        help="complete: the paper's completion metrics; edit: an edit model on edit rows (csgpt dataset --edits, "
        "--removals): valid, exact, cells kept, damaged, seconds",
    )
    p.add_argument("--model", help="the model to evaluate (default: the shipped no-text model, or edit model)")
    p.add_argument(
        "--text-model",
        help="also evaluate this text model on the same pairs (Table 3); 'default' for the shipped one",
    )
    p.add_argument("--data", required=True, help="a dataset folder (csgpt dataset or build output)")
    p.add_argument("-o", "--output", required=True, help="folder for the report")
    p.add_argument("--split", default=d.split, help="the split to complete")
    p.add_argument("--limit", type=int, help="evaluate this many pairs, drawn with --seed (default: all)")
    p.add_argument(
        "--text-phrasing",
        choices=TEXT_PHRASINGS,
        default=d.text_phrasing,
        help="describer: prompt a text model with each pair's text; heldout: with a phrasing of it that training "
        "never uses (synonyms, other order, a sentence around it), text following judged against the text",
    )
    p.add_argument(
        "--source",
        action="append",
        dest="sources",
        metavar="NAME",
        help="only the pairs of this source (mfcad, abc, kicad, synthetic) or kind (real, synthetic); may be repeated",
    )
    p.add_argument(
        "--instruction-phrasing",
        type=int,
        default=0,
        metavar="N",
        help="with --task edit: edit by each instruction's phrasing N (0: the plainest, the default; an edit of "
        "fewer phrasings uses its last)",
    )
    add_config_flags(p.add_argument_group("decoding (of every pair)"), DecodingConfig, d.decoding)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if args.task == "edit":
        return _run_edits(args)
    from csgpt.evaluate.report import table1
    from csgpt.evaluate.run import EvaluateOptions, evaluate

    options = EvaluateOptions(
        args.split,
        args.limit,
        DecodingConfig(**given_fields(args, DecodingConfig)),
        text_phrasing=args.text_phrasing,
        sources=args.sources,
    )
    models: list[tuple[str, str | None]] = [("no_text" if args.text_model else "model", args.model)]
    if args.text_model:
        models.append(("text", None if args.text_model == "default" else args.text_model))
    summary = evaluate(args.data, args.output, models, options, progress=not args.no_progress)
    print("\n".join(table1(summary)))
    print(f"wrote {args.output}/report.md")
    return 0


def _run_edits(args: argparse.Namespace) -> int:
    from csgpt.evaluate.edits import EditEvaluateOptions, evaluate_edits, report_lines

    if args.text_model or args.sources:
        raise SystemExit("csgpt evaluate --task edit: --text-model and --source are for completions")
    if args.instruction_phrasing < 0:
        raise SystemExit("csgpt evaluate: --instruction-phrasing must be 0 or more")
    decoding = DecodingConfig(**given_fields(args, DecodingConfig))
    options = EditEvaluateOptions(args.split, args.limit, decoding, args.instruction_phrasing)
    summary = evaluate_edits(args.model, args.data, args.output, options, progress=not args.no_progress)
    print("\n".join(report_lines(summary)))
    print(f"wrote {args.output}/report.md")
    return 0
