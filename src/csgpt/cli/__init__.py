"""The ``csgpt`` command: one subcommand per pipeline stage, each a thin wrapper over the library."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from csgpt import __version__
from csgpt.cli import (
    annotate,
    check,
    complete,
    convert,
    dataset,
    edit,
    evaluate,
    example,
    export,
    render,
    serve,
    synth,
    train,
)
from csgpt.errors import CsgptError

__all__ = ["main"]

COMMANDS = (synth, convert, dataset, annotate, train, complete, edit, evaluate, serve, render, export, check, example)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="csgpt", description=__doc__)
    parser.add_argument("--version", action="version", version=f"csgpt {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMANDS:
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 a check failed, 2 bad input)."""
    args = build_parser().parse_args(argv)
    try:
        status: int = args.run(args)
    except CsgptError as e:
        print(f"csgpt {args.command}: {e}", file=sys.stderr)
        return 2
    return status
