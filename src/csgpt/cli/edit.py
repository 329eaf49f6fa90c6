"""``csgpt edit PART --instruction "..." [--model DIR] -o out/``: a whole part changed by an instruction, checked."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from csgpt.cli.flags import add_config_flags, given_fields
from csgpt.complete.settings import DecodingConfig

__all__ = ["add_parser"]


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "edit",
        help="change a whole part by an instruction ('make the plate 3 mm thicker'), every other cell kept",
        description="Writes OUT/before.py, after.py, edit.png (before beside after, the added cells in colour), "
        "after.step and report.json (every answer and its checks). Exit status 1 when no answer passes.",
    )
    p.add_argument("part", help="a script (.py, for example examples/simple/plate_with_hole.py) or a STEP file")
    p.add_argument("-i", "--instruction", required=True, help="what to change, e.g. 'make the hole 2 mm wider'")
    p.add_argument("-o", "--output", required=True, help="folder for the result")
    p.add_argument("--model", help="a `csgpt train` output trained on edit rows (default: the shipped edit model)")
    add_config_flags(p.add_argument_group("decoding"), DecodingConfig, DecodingConfig())
    p.add_argument("--no-render", action="store_true", help="skip edit.png")
    p.add_argument("--no-step", action="store_true", help="skip after.step")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from csgpt.edit import edit
    from csgpt.edit.outputs import write_edit_outputs

    result = edit(
        args.part,
        args.instruction,
        args.model,
        DecodingConfig(**given_fields(args, DecodingConfig)),
        progress=lambda line: print(f"... {line}", file=sys.stderr),
    )
    late = f"; stopped at the time limit ({result.settings['time_limit']:g} s)" if result.timed_out else ""
    print(f"wrote {len(result.candidates)} answers in {result.seconds:.2f} s{late}")
    for i, c in enumerate(result.candidates):
        mark = "*" if c is result.best else " "
        verdict = "passed" if c.passed else c.stopped or "; ".join(c.verdict.problems)
        head = c.text.split("\n", 1)[0]
        print(f" {mark} answer {i + 1}: log-prob {c.log_prob:9.2f}, {head}: {verdict}")
    if result.best is None:
        print(f"csgpt edit: {result.why_none()}; nothing written", file=sys.stderr)
        return 1
    written = write_edit_outputs(result, args.output, render=not args.no_render, step=not args.no_step)
    removed = " ".join(result.removed) or "nothing"
    if result.changed:
        print(
            f"best: changed surfaces {' '.join(result.changed)}, so cells {removed} of {len(result.before.cells)} "
            "changed and the others kept"
        )
    else:
        print(
            f"best: removed {removed} of {len(result.before.cells)} cells, added {len(result.added)}; "
            f"{len(result.cells)} cells after"
        )
    print("wrote " + ", ".join(str(p) for p in written.values()))
    return 0
