"""How much faster the fast checks are than the CAD kernel's reference checks, on 10-cell parts.

Runs :func:`csgpt.csg.check_part` and :func:`csgpt.cad.reference.reference_check_part` on the
same parts, on one core, several times each, and prints the median CPU milliseconds per part
(process time, so that other work on the machine does not count) and their ratio. Targets: the
fast checks take under 20 ms per part and run at least 50x faster.

    python bench/check_speed.py [--repeats 30] [--reference-repeats 3]
"""

from __future__ import annotations

import argparse
import functools
import os
import statistics
import time
from collections.abc import Callable

from csgpt.csg import Part, check_part
from csgpt.csg.checks import PartCheck
from csgpt.csg.shapes import box, capped_cylinder, cylinder
from csgpt.examples import pillar_block

FAST_TARGET_MS = 20.0
RATIO_TARGET = 50.0


def shaft_train() -> Part:
    """Ten coaxial steps along x, every other one bored: every cell a prism."""
    cells = []
    for i in range(10):
        r = 8 + 4 * (i % 3)
        cells.append(capped_cylinder(0, (0, 0), r, 10 * i, 10 * (i + 1), bore=3 if i % 2 else None))
    return Part(tuple(cells))


def drilled_tiles() -> Part:
    """A 3 x 3 plate of tiles, holes through them along z and x, and a boss on the middle tile."""
    cells = []
    for i in range(3):
        for j in range(3):
            lo, hi = (20 * i, 20 * j, 0), (20 * (i + 1), 20 * (j + 1), 12)
            holes = [cylinder(2, (20 * i + 10, 20 * j + 10), 3)]
            if (i + j) % 2:
                holes.append(cylinder(0, (20 * j + 6, 6), 2))
            cells.append(box(lo, hi, holes=holes))
    cells.append(capped_cylinder(2, (30, 30), 6, 12, 30, bore=3))
    return Part(tuple(cells))


def crossed_frame() -> Part:
    """A square frame of four bars, four posts along z, and rods along x and y through the posts."""
    bars = [
        box((0, 0, 0), (60, 10, 10)),
        box((0, 50, 0), (60, 60, 10)),
        box((0, 10, 0), (10, 50, 10), holes=[cylinder(1, (5, 5), 2)]),
        box((50, 10, 0), (60, 50, 10), holes=[cylinder(1, (55, 5), 2)]),
    ]
    posts = [capped_cylinder(2, c, 4, 10, 40) for c in ((5, 5), (55, 5), (5, 55), (55, 55))]
    rods = [capped_cylinder(0, (5, 30), 3, 0, 60), capped_cylinder(1, (55, 30), 3, 0, 60)]
    return Part((*bars, *posts, *rods))


PARTS: dict[str, Callable[[], Part]] = {
    "pillar_block": pillar_block,
    "shaft_train": shaft_train,
    "drilled_tiles": drilled_tiles,
    "crossed_frame": crossed_frame,
}


def median_ms(run: Callable[[], PartCheck], repeats: int) -> tuple[float, PartCheck]:
    """The median CPU time of ``repeats`` runs in milliseconds, and the last result."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        result = run()
        times.append(1000.0 * (time.process_time() - start))
    return statistics.median(times), result


def same_verdicts(fast: PartCheck, reference: PartCheck) -> bool:
    contacts = {k for k in fast.contacts if k not in fast.overlaps}
    return (
        fast.bounded == reference.bounded
        and fast.overlaps.keys() == reference.overlaps.keys()
        and contacts == reference.contacts.keys()
        and fast.components == reference.components
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30, help="runs of the fast checks per part")
    parser.add_argument("--reference-repeats", type=int, default=3, help="runs of the reference checks per part")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    from csgpt.cad.reference import reference_check_part

    print(f"median CPU time of {args.repeats} fast and {args.reference_repeats} reference runs per part, one core\n")
    header = f"{'part':<16}{'cells':>6}{'fast ms':>10}{'reference ms':>14}{'ratio':>8}  same verdicts"
    print(header)
    print("-" * len(header))
    fast_times, ratios = [], []
    for name, make in PARTS.items():
        part = make()
        check_part(part)  # warm the caches once
        fast_ms, fast = median_ms(functools.partial(check_part, part), args.repeats)
        reference_ms, reference = median_ms(functools.partial(reference_check_part, part), args.reference_repeats)
        ratio = reference_ms / fast_ms
        fast_times.append(fast_ms)
        ratios.append(ratio)
        agree = "yes" if same_verdicts(fast, reference) else "NO"
        print(f"{name:<16}{len(part):>6}{fast_ms:>10.2f}{reference_ms:>14.1f}{ratio:>7.0f}x  {agree}")
    print("-" * len(header))
    slowest, least = max(fast_times), min(ratios)
    met = {True: "met", False: "MISSED"}
    print(f"slowest fast part: {slowest:.2f} ms (target < {FAST_TARGET_MS:.0f} ms): {met[slowest < FAST_TARGET_MS]}")
    print(f"smallest ratio: {least:.0f}x (target >= {RATIO_TARGET:.0f}x): {met[least >= RATIO_TARGET]}")


if __name__ == "__main__":
    main()
