"""Completing a part with tilted planes against its axis-aligned twin: the time ratio.

Each twin pair is the same input but for one plane: in the tilted input it is a chamfer, a
GEOUNED-style auxiliary plane or a turned face (``openmc.Plane``); in the twin it is an axis plane
at about the same place. Both are completed by ``csgpt.complete.complete`` with the same model,
settings and seeds, one after the other, so machine noise weighs on both. Printed: per pair and
seed the wall seconds of each and whether a candidate passed, then the median seconds of each
side and their ratio (target: tilted at most 1.5x the twin).

    python bench/tilted_complete_speed.py [--model DIR] [--seeds 5] [--threads 2]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from collections.abc import Callable
from pathlib import Path

from csgpt.csg import Cell, Halfspace, Plane, XPlane, YPlane
from csgpt.csg.shapes import box, cylinder
from csgpt.script import write_script

RATIO_TARGET = 1.5
S2 = math.sqrt(0.5)

Twin = tuple[list[Cell], list[Cell], str]
"""The tilted input's cells, its twin's, and which face the completion builds on (the top)."""


def chamfered_plate() -> Twin:
    """A 60 x 40 x 12 plate with a hole: its left edge chamfered 3 in 4, or cut square."""
    plate = box((0, 0, 0), (60, 40, 12), holes=[cylinder(2, (30, 20), 6)])
    chamfer = Halfspace(Plane(0.6, 0.0, -0.8, -7.2), 1)
    square = Halfspace(XPlane(2.0), 1)
    return [Cell((*plate.halfspaces, chamfer))], [Cell((*plate.halfspaces, square))], "top"


def split_block() -> Twin:
    """A 40 x 40 x 10 block with a hole, split in two through the hole's axis at 45 degrees, or square."""
    block = box((0, 0, 0), (40, 40, 10), holes=[cylinder(2, (20, 20), 5)])
    tilted = Plane(S2, -S2, 0.0, 0.0)  # x = y
    square = YPlane(20.0)
    return (
        [Cell((*block.halfspaces, Halfspace(tilted, -1))), Cell((*block.halfspaces, Halfspace(tilted, 1)))],
        [Cell((*block.halfspaces, Halfspace(square, -1))), Cell((*block.halfspaces, Halfspace(square, 1)))],
        "top",
    )


def sloped_step() -> Twin:
    """Two blocks side by side; the second's top slopes down 3 in 4 along x, or steps down square."""
    first = box((0, 0, 0), (20, 30, 15))
    second = box((20, 0, 0), (45, 30, 15))
    slope = Halfspace(Plane(0.6, 0.0, 0.8, 0.6 * 20.0 + 0.8 * 15.0), -1)  # through (20, 15) in x, z
    step = Halfspace(XPlane(40.0), -1)
    return [first, Cell((*second.halfspaces, slope))], [first, Cell((*second.halfspaces, step))], "top"


TWINS: dict[str, Callable[[], Twin]] = {
    "chamfered_plate": chamfered_plate,
    "split_block": split_block,
    "sloped_step": sloped_step,
}


def script_of(cells: list[Cell]) -> str:
    """The input script, reusing the top face of its first cell (the highest z plane it is below)."""
    top = max(
        (h.surface for h in cells[0].halfspaces if h.sense < 0 and type(h.surface).__name__ == "ZPlane"),
        key=lambda s: s.z0,  # type: ignore[union-attr]
    )
    return write_script(cells, reuse=(top,))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--model", help="model folder (default: the shipped no-text model)")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--num-candidates", type=int, default=8)
    parser.add_argument("--threads", type=int, default=1, help="torch threads while sampling (the product's default)")
    parser.add_argument("--json", help="also write the numbers here")
    args = parser.parse_args()

    from csgpt.complete import complete, load_model

    model = load_model(args.model)
    complete(script_of(chamfered_plate()[1]), model=model, num_candidates=2, seed=99, threads=args.threads)  # warm-up
    seconds: dict[str, list[float]] = {"tilted": [], "aligned": []}
    rows = []
    for name, make in TWINS.items():
        tilted, aligned, _ = make()
        for seed in range(args.seeds):
            row: dict[str, object] = {"twin": name, "seed": seed}
            for side, cells in (("tilted", tilted), ("aligned", aligned)):
                start = time.perf_counter()
                result = complete(
                    script_of(cells), model=model, num_candidates=args.num_candidates, seed=seed, threads=args.threads
                )
                wall = time.perf_counter() - start
                seconds[side].append(wall)
                row[side] = round(wall, 2)
                row[f"{side}_passed"] = result.best is not None
            rows.append(row)
            print(json.dumps(row), flush=True)
    tilted_median, aligned_median = statistics.median(seconds["tilted"]), statistics.median(seconds["aligned"])
    ratio = tilted_median / aligned_median
    numbers = {
        "completions_per_side": len(seconds["tilted"]),
        "tilted_median_s": round(tilted_median, 2),
        "aligned_median_s": round(aligned_median, 2),
        "ratio_of_medians": round(ratio, 2),
        "tilted_passed": sum(bool(r["tilted_passed"]) for r in rows),
        "aligned_passed": sum(bool(r["aligned_passed"]) for r in rows),
        "threads": args.threads,
    }
    print(json.dumps(numbers, indent=1))
    verdict = "met" if ratio <= RATIO_TARGET else "NOT met"
    print(f"tilted / aligned median seconds: {ratio:.2f} (target <= {RATIO_TARGET}: {verdict})")
    if args.json:
        Path(args.json).write_text(json.dumps({"rows": rows, **numbers}, indent=1) + "\n")


if __name__ == "__main__":
    main()
