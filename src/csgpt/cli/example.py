"""``csgpt example NAME -o FILE``: write one of the parts the project makes, as a script."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from csgpt.examples import EXAMPLES
from csgpt.script import write_script

__all__ = ["add_parser"]


def add_parser(sub: Any) -> None:
    p = sub.add_parser("example", help="write a bundled example part as a script")
    p.add_argument("name", nargs="?", choices=sorted(EXAMPLES), help="which example (omit to list them)")
    p.add_argument("-o", "--output", help="file to write (default: print)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if args.name is None:
        for name, build in EXAMPLES.items():
            print(f"{name:<14} {len(build())} cells  {(build.__doc__ or '').splitlines()[0]}")
        return 0
    text = write_script(EXAMPLES[args.name]().cells)
    if args.output:
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        Path(args.output).write_text(text, encoding="utf-8")
        print(f"wrote {args.output}")
    else:
        print(text, end="")
    return 0
