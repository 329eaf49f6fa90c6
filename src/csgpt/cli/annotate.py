"""``csgpt annotate DATA [--annotator describe|vlm]``: fill the dataset's text column, and report."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from csgpt.annotate.annotate import ANNOTATE_PHRASINGS, ANNOTATORS, AnnotateOptions
from csgpt.annotate.vlm import VlmOptions

__all__ = ["add_parser", "options_from"]


def add_parser(sub: Any) -> None:
    a, v = AnnotateOptions(), VlmOptions()
    p = sub.add_parser("annotate", help="write a short text for the output of each pair (offline, or a VLM)")
    p.add_argument("data", help="a dataset folder written by `csgpt dataset`")
    p.add_argument(
        "--annotator",
        choices=ANNOTATORS,
        default=a.annotator,
        help="describe: offline, from the cells; vlm: the paper's prompt",
    )
    p.add_argument("--splits", default=",".join(a.splits), help="comma-separated splits to annotate")
    p.add_argument(
        "--phrasings",
        choices=ANNOTATE_PHRASINGS,
        default=a.phrasings,
        help="describer: its own note; train: the train split's notes in one of several training phrasings "
        "per row (other splits keep the describer's note); give --overwrite to rewrite notes already there",
    )
    p.add_argument("--overwrite", action="store_true", help="annotate rows that have text already (a failure keeps it)")
    p.add_argument("--limit", type=int, help="annotate at most this many rows in this run")
    p.add_argument("--workers", type=int, default=a.workers, help="processes (describe) or requests in flight (vlm)")
    p.add_argument("--cache", help="folder of the VLM's answers (default: DATA/.annotate-cache)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    g = p.add_argument_group("vlm")
    g.add_argument("--base-url", default=v.base_url, help="an OpenAI-compatible API root, up to /v1")
    g.add_argument("--model", default=v.model, help="the model name the endpoint knows")
    g.add_argument("--api-key-env", default=v.api_key_env, help="environment variable holding the API key")
    g.add_argument("--retries", type=int, default=v.retries, help="tries after the first, per request")
    g.add_argument("--timeout", type=float, default=v.timeout, help="seconds to wait for one answer")
    g.add_argument("--prompt", default=v.prompt, help="the text sent with each picture (default: the paper's)")
    p.set_defaults(run=run)


def options_from(args: argparse.Namespace) -> AnnotateOptions:
    vlm = VlmOptions(
        base_url=args.base_url,
        model=args.model,
        api_key_env=args.api_key_env,
        prompt=args.prompt,
        workers=max(1, args.workers) if args.annotator == "vlm" else VlmOptions().workers,
        retries=args.retries,
        timeout=args.timeout,
    )
    return AnnotateOptions(
        annotator=args.annotator,
        splits=tuple(s.strip() for s in args.splits.split(",") if s.strip()),
        overwrite=args.overwrite,
        limit=args.limit,
        workers=args.workers if args.annotator == "describe" else 1,
        cache_dir=args.cache,
        vlm=vlm,
        phrasings=args.phrasings,
    )


def run(args: argparse.Namespace) -> int:
    from csgpt.annotate.annotate import annotate_dataset

    report = annotate_dataset(args.data, options_from(args), progress=not args.no_progress)
    for where, reason in report.failures:
        print(f"  failed {where}: {reason}")
    if report.failed > len(report.failures):
        print(f"  ... and {report.failed - len(report.failures)} more failures")
    print(
        f"annotated {report.annotated} ({report.cached} from the cache), failed {report.failed}, "
        f"skipped {report.skipped} (text already); {report.shards} shards written in {args.data}; "
        f"{report.seconds:.1f} s"
    )
    if report.stopped:
        print(f"csgpt annotate: stopped early: {report.stopped} (the same command goes on later)", file=sys.stderr)
        return 2
    return 1 if report.failed else 0
