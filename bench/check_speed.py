"""How much faster the fast checks are than the CAD kernel's reference checks, on 10-cell parts.

Runs :func:`csgpt.csg.check_part` and :func:`csgpt.cad.reference.reference_check_part` on the
same parts, on one core, several times each, and prints the median CPU milliseconds per part
(process time, so that other work on the machine does not count) and their ratio. Targets: the
fast checks take under 20 ms per part and run at least 50x faster. The parts are axis-aligned
ones and ones with tilted planes (chamfers, GEOUNED's auxiliary planes, turned blocks); with
``--parts DIR`` the parts of a ``csgpt convert`` folder that have tilted planes are timed too
(real parts, of however many cells they have); where the kernel and the core disagree on a
cell's volume, a sampled estimate says which one it supports. Every fast run starts cold: what
the core keeps of cells it has seen is forgotten first.

    python bench/check_speed.py [--repeats 30] [--reference-repeats 3] [--parts parts/ --max-parts 8]
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path

from csgpt.csg import Cell, Halfspace, Part, Plane, check_part, clear_caches
from csgpt.csg.checks import PartCheck
from csgpt.csg.shapes import box, capped_cylinder, cylinder
from csgpt.errors import GeometryError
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


def _cut(cell: Cell, plane: Plane, sense: int) -> Cell:
    return Cell((*cell.halfspaces, Halfspace(plane, sense)))  # type: ignore[arg-type]


def chamfered_tiles() -> Part:
    """The drilled tiles with every tile's outer top edges chamfered at 45 degrees or 3 in 4."""
    tiles = list(drilled_tiles().cells)
    s2 = math.sqrt(0.5)
    for index, (i, j) in enumerate((i, j) for i in range(3) for j in range(3)):
        if i == 0:
            tiles[index] = _cut(tiles[index], Plane(s2, 0.0, -s2, -s2 * 8.0), 1)  # x - z >= -8
        if i == 2:
            tiles[index] = _cut(tiles[index], Plane(0.6, 0.0, 0.8, 0.6 * 58.0 + 0.8 * 12.0), -1)
        if j == 0:
            tiles[index] = _cut(tiles[index], Plane(0.0, s2, -s2, -s2 * 8.0), 1)
    return Part(tuple(tiles))


def split_flange() -> Part:
    """A bored plate cut into eight sectors by axis planes and 45-degree planes through the bore's
    axis (as GEOUNED splits it), and a bored boss on top split in two by a diagonal plane."""
    s2 = math.sqrt(0.5)
    plate = box((0, 0, 0), (80, 80, 10), holes=[cylinder(2, (40, 40), 10)])
    diagonal, anti = Plane(s2, -s2, 0.0, 0.0), Plane(s2, s2, 0.0, s2 * 80.0)  # x = y and x + y = 80
    x_mid, y_mid = Plane(1.0, 0.0, 0.0, 40.0), Plane(0.0, 1.0, 0.0, 40.0)
    # The eight 45-degree sectors around the bore's axis, each between two of the four planes.
    bounds = [(y_mid, 1, diagonal, 1), (diagonal, -1, x_mid, 1), (x_mid, -1, anti, 1), (anti, -1, y_mid, 1)]
    bounds += [(y_mid, -1, diagonal, -1), (diagonal, 1, x_mid, -1), (x_mid, 1, anti, -1), (anti, 1, y_mid, -1)]
    sectors = [_cut(_cut(plate, p, ps), q, qs) for p, ps, q, qs in bounds]
    boss = capped_cylinder(2, (40, 40), 18, 10, 22, bore=10)
    return Part((*sectors[:8], _cut(boss, diagonal, -1), _cut(boss, diagonal, 1)))


def turned_stairs() -> Part:
    """Ten blocks turned about z by atan(3/4), side by side, each a step higher than the last."""
    n, m = (0.8, 0.6, 0.0), (-0.6, 0.8, 0.0)
    cells = []
    for i in range(10):
        faces = (
            Halfspace(Plane(*n, 10.0 * i), 1),
            Halfspace(Plane(*n, 10.0 * (i + 1)), -1),
            Halfspace(Plane(*m, 0.0), 1),
            Halfspace(Plane(*m, 30.0), -1),
        )
        cells.append(Cell((*box((0, 0, 0), (1, 1, 5 + 2 * i)).halfspaces[4:], *faces)))
    return Part(tuple(cells))


PARTS: dict[str, Callable[[], Part]] = {
    "pillar_block": pillar_block,
    "shaft_train": shaft_train,
    "drilled_tiles": drilled_tiles,
    "crossed_frame": crossed_frame,
    "chamfered_tiles": chamfered_tiles,
    "split_flange": split_flange,
    "turned_stairs": turned_stairs,
}


def converted_parts(folder: Path, most: int) -> dict[str, Callable[[], Part]]:
    """The parts of a ``csgpt convert`` folder that have tilted planes, fewest cells first."""
    from csgpt.script import read_script_file

    found = []
    for path in sorted(folder.glob("*.py")):
        part = read_script_file(path).part
        if any(isinstance(s, Plane) for s in part.surfaces):
            found.append((len(part), path.stem, part))
    found.sort(key=lambda t: (t[0], t[1]))
    return {name: functools.partial(lambda p: p, part) for _, name, part in found[:most]}


def median_ms(run: Callable[[], PartCheck], repeats: int) -> tuple[float, PartCheck]:
    """The median CPU time of ``repeats`` cold runs in milliseconds, and the last result."""
    times = []
    for _ in range(repeats):
        clear_caches()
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


def sampled_side(part: Part, fast: PartCheck, reference: PartCheck) -> str:
    """Where the two disagree on a cell's volume, which one a sampled estimate of it supports."""
    from csgpt.cad.reference import monte_carlo_volume
    from csgpt.cad.solids import world_box

    world = world_box(part.cells)
    sides = set()
    for cell, f, r in zip(part.cells, fast.volumes, reference.volumes):
        if abs(f - r) <= 1e-6 * max(1.0, abs(r)):
            continue
        estimate, sigma = monte_carlo_volume(cell, world, 400_000)
        sides.add("fast" if abs(f - estimate) <= abs(r - estimate) else "kernel")
    return "sampling sides with " + ("/".join(sorted(sides)) if sides else "neither (volumes agree)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30, help="runs of the fast checks per part")
    parser.add_argument("--reference-repeats", type=int, default=3, help="runs of the reference checks per part")
    parser.add_argument("--parts", type=Path, help="a csgpt convert folder: also time its parts with tilted planes")
    parser.add_argument("--max-parts", type=int, default=8, help="most converted parts to time (fewest cells first)")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    from csgpt.cad.reference import reference_check_part

    print(f"median CPU time of {args.repeats} fast and {args.reference_repeats} reference runs per part, one core\n")
    header = f"{'part':<16}{'cells':>6}{'fast ms':>10}{'reference ms':>14}{'ratio':>8}  same verdicts"
    print(header)
    print("-" * len(header))
    fast_times, ratios = [], []
    parts = dict(PARTS)
    if args.parts:
        parts.update(converted_parts(args.parts, args.max_parts))
    for name, make in parts.items():
        part = make()
        check_part(part)  # first-call costs (imports, quadrature nodes) stay out of the numbers
        fast_ms, fast = median_ms(functools.partial(check_part, part), args.repeats)
        try:
            reference_ms, reference = median_ms(functools.partial(reference_check_part, part), args.reference_repeats)
        except GeometryError as e:  # the kernel's own runs disagree: no reference to time or compare
            print(f"{name[:15]:<16}{len(part):>6}{fast_ms:>10.2f}{'-':>14}{'-':>8}  no reference: {str(e)[:70]}")
            continue
        ratio = reference_ms / fast_ms
        if len(part) <= 10:
            fast_times.append(fast_ms)
        ratios.append(ratio)
        agree = "yes" if same_verdicts(fast, reference) else f"NO, {sampled_side(part, fast, reference)}"
        print(f"{name[:15]:<16}{len(part):>6}{fast_ms:>10.2f}{reference_ms:>14.1f}{ratio:>7.0f}x  {agree}")
    print("-" * len(header))
    slowest, least = max(fast_times), min(ratios)
    met = {True: "met", False: "MISSED"}
    print(
        f"slowest fast part of 10 cells or fewer: {slowest:.2f} ms (target < {FAST_TARGET_MS:.0f} ms): "
        f"{met[slowest < FAST_TARGET_MS]}"
    )
    print(f"smallest ratio: {least:.0f}x (target >= {RATIO_TARGET:.0f}x): {met[least >= RATIO_TARGET]}")


if __name__ == "__main__":
    main()
