"""``csgpt render SCRIPT [COMPLETION] -o part.png``: four views, the input grey and the output in colour."""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from typing import Any

from csgpt.csg.cells import Cell
from csgpt.errors import CsgptError

__all__ = ["add_parser", "add_part_arguments", "load_part"]


def add_part_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("script", help="a part script, or the input script of a pair")
    p.add_argument("completion", nargs="?", help="a completion that continues SCRIPT (drawn as the output)")
    p.add_argument(
        "--split",
        type=int,
        metavar="K",
        help="with a full script: its first K cells are the input, the rest the output (default: all output)",
    )


def load_part(args: argparse.Namespace) -> tuple[Sequence[Cell], Sequence[Cell]]:
    """The input cells and the output cells that SCRIPT, COMPLETION and --split name.

    Raises:
        CsgptError: an unreadable script, or a --split that does not fit.
    """
    from csgpt.script import read_completion, read_script_file

    script = read_script_file(args.script)
    if args.completion:
        if args.split is not None:
            raise CsgptError("--split is for a full script; with a COMPLETION the input is SCRIPT")
        try:
            with open(args.completion, encoding="utf-8") as f:
                text = f.read()
        except (OSError, UnicodeDecodeError) as e:
            raise CsgptError(f"{args.completion}: cannot read the completion: {e}") from None
        return script.cells, read_completion(text, script, source=args.completion).cells
    k = 0 if args.split is None else args.split
    if not 0 <= k < len(script.cells):
        raise CsgptError(
            f"--split {k}: {args.script} has {len(script.cells)} cells; K must be within 0..{len(script.cells) - 1}"
        )
    return script.cells[:k], script.cells[k:]


def add_parser(sub: Any) -> None:
    from csgpt.render.views import RenderOptions

    d = RenderOptions()
    p = sub.add_parser("render", help="draw four views of a part as a PNG (input grey, output in colour)")
    add_part_arguments(p)
    p.add_argument("-o", "--output", required=True, help="the PNG file to write")
    p.add_argument(
        "--size", type=int, default=d.size, help="pixels on a side of each view (the picture is 2 x 2 views)"
    )
    p.add_argument("--supersample", type=int, default=d.supersample, help="rays per pixel along each side")
    p.add_argument("--color-cells", action="store_true", help="a colour per output cell, and every cell boundary drawn")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from csgpt.render.png import write_png
    from csgpt.render.views import RenderOptions, render

    input_cells, output_cells = load_part(args)
    start = time.perf_counter()
    image = render(input_cells, output_cells, RenderOptions(args.size, args.supersample, args.color_cells))
    write_png(image, args.output)
    print(
        f"wrote {args.output}: {len(input_cells)} input and {len(output_cells)} output cells, "
        f"{image.shape[1]}x{image.shape[0]} px, {time.perf_counter() - start:.2f} s"
    )
    return 0
