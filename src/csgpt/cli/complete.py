"""``csgpt complete INPUT [--reuse S2,S6] [--text "..."] [--model DIR] -o out/``: a checked completion."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from csgpt.cli.flags import add_config_flags, given_fields
from csgpt.complete.settings import FIT_ROOM, DecodingConfig

__all__ = ["add_parser"]


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "complete",
        help="complete a partial part at chosen surfaces (grammar-constrained, geometry-checked)",
        description="Writes OUT/input.py, completion.py, part.py (input + completion), part.png, part.step "
        "and report.json (every candidate and its checks). Exit status 1 when no candidate passes.",
    )
    p.add_argument("input", help="a script (.py, for example examples/boss_plate.py) or a STEP file (converted first)")
    p.add_argument("-o", "--output", required=True, help="folder for the result")
    p.add_argument("--reuse", help="surfaces to build on, comma-separated (default: the script's reuse line)")
    p.add_argument(
        "--cells",
        type=int,
        help="keep only N of the input's cells, those around the reuse surfaces (default: all of them, or when "
        "they are too long a prompt for the model, as many as leave it "
        f"{FIT_ROOM} tokens to complete with)",
    )
    p.add_argument(
        "--beside",
        action="store_true",
        help="let the completion lie beside the input under a reuse surface, as in GEOUNED's training pairs "
        "(default: built on the reuse surfaces as faces, from the side away from the input)",
    )
    p.add_argument("--text", help="what the completion should be, e.g. 'cylindrical boss on top'")
    p.add_argument("--model", help="a `csgpt train` output folder (default: the shipped model, text or no-text)")
    add_config_flags(p.add_argument_group("decoding"), DecodingConfig, DecodingConfig())
    p.add_argument("--no-render", action="store_true", help="skip part.png")
    p.add_argument("--no-step", action="store_true", help="skip part.step")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from csgpt.complete import complete, read_input, write_outputs
    from csgpt.complete.inputs import cells_around, reuse_surfaces

    reuse = None if args.reuse is None else [n.strip() for n in args.reuse.split(",") if n.strip()]
    source = args.input
    if args.cells is not None:
        script = read_input(args.input)
        source = cells_around(script, reuse_surfaces(script, reuse), args.cells)
        reuse = None if reuse is None else [n for n in reuse if script.names[n] in source.names.values()]
    result = complete(
        source,
        reuse,
        args.text,
        args.model,
        DecodingConfig(**given_fields(args, DecodingConfig)),
        progress=lambda line: print(f"... {line}", file=sys.stderr),
        fit=args.cells is None,
        on_faces=not args.beside,
    )
    unjudged = f", {result.unjudged} of them because the checks could not judge them" if result.unjudged else ""
    print(
        f"sampled {len(result.candidates)} candidates in {result.seconds:.2f} s "
        f"({result.redraws} cells drawn again as they were written{unjudged}); "
        f"{result.rejected} rejected by the checks"
        + (f"; stopped at the time limit ({result.settings['time_limit']:g} s)" if result.timed_out else "")
    )
    for i, c in enumerate(result.candidates):
        mark = "*" if c is result.best else " "
        verdict = "passed" if c.passed else "; ".join(c.problems)
        if c.passed and c.cut_short:
            verdict += " (ends after its last sound cell)"
        if c.follows is not None:
            verdict += f", has {c.follows:.0%} of what the text says"
        if c.overhang is not None and not c.stays_on_face:
            verdict += f", reaches {c.overhang:.3g} mm past the face"
        if c.trimmed is not None:
            verdict += f", cut back to the face (it reached {c.trimmed:.3g} mm past)"
        print(f" {mark} candidate {i + 1}: log-prob {c.log_prob:9.2f}, {c.tokens:4d} tokens: {verdict}")
    if result.best is None:
        print(f"csgpt complete: {result.why_none()}; nothing written", file=sys.stderr)
        return 1
    checks = ", ".join(k for k, ok in result.checks.items() if ok)
    written = write_outputs(result, args.output, render=not args.no_render, step=not args.no_step)
    what = f"{result.note}, " if result.note else ""
    count = len(result.cells)
    print(f"best: {what}{count} {'cell' if count == 1 else 'cells'}, checks passed: {checks}")
    print("wrote " + ", ".join(str(p) for p in written.values()))
    return 0
