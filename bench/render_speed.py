"""How long the four-view picture of a part takes: median seconds per part, on one core.

Renders every example part (input: its first cell, output: the rest, as the annotator sees a
pair) at the default size, several times each, and prints the median per part and the slowest.
The target is under 1 s for a part of up to 10 cells. With ``--png DIR`` it also writes the
pictures, to look at.

    python bench/render_speed.py [--repeats 5] [--size 320] [--png DIR]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

from csgpt.examples import EXAMPLES
from csgpt.render.png import encode_png, write_png
from csgpt.render.views import RenderOptions, render

TARGET_S = 1.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="renders per part")
    parser.add_argument("--size", type=int, default=RenderOptions().size, help="pixels on a side of each view")
    parser.add_argument("--png", type=Path, help="folder to write the pictures to")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    options = RenderOptions(size=args.size)
    print(f"median of {args.repeats} renders per part, {2 * args.size} x {2 * args.size} px, one core\n")
    header = f"{'part':<16}{'cells':>6}{'render s':>10}{'png s':>8}"
    print(header)
    print("-" * len(header))
    medians = []
    for name, make in EXAMPLES.items():
        cells = make().cells
        render(cells[:1], cells[1:], options)  # warm up
        times, png_times = [], []
        for _ in range(args.repeats):
            start = time.perf_counter()
            image = render(cells[:1], cells[1:], options)
            middle = time.perf_counter()
            encode_png(image)
            times.append(middle - start)
            png_times.append(time.perf_counter() - middle)
        medians.append(statistics.median(times) + statistics.median(png_times))
        print(f"{name:<16}{len(cells):>6}{statistics.median(times):>10.3f}{statistics.median(png_times):>8.3f}")
        if args.png:
            write_png(image, args.png / f"{name}.png")
    print("-" * len(header))
    slowest = max(medians)
    verdict = "met" if slowest < TARGET_S else "MISSED"
    print(
        f"median over parts: {statistics.median(medians):.3f} s; "
        f"slowest: {slowest:.3f} s (target < {TARGET_S:.0f} s): {verdict}"
    )


if __name__ == "__main__":
    main()
