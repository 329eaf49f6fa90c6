"""The checks' worst case within the script reader's limits: refused in bounded time, never run for hours.

Builds parts at the edge of what the reader accepts (:class:`csgpt.script.reader.Limits`: 400
cells) and of what the checks take (:data:`csgpt.csg.work.MAX_CYLINDERS_PER_CELL` cylinders a
cell), every cell drilled by holes along the three axes that cross one another and every cell
overlapping every other, and prints the CPU seconds until the checks answer or refuse, with the
answer. Also every part of a ``csgpt convert`` folder (``--parts``): how many are checked, in how
long, and the slowest with the work units they spent, against the budget.

    python bench/check_worst_case.py [--parts parts/]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from csgpt.csg import Cell, check_part, clear_caches
from csgpt.csg.work import MAX_CYLINDERS_PER_CELL, MAX_WORK, bounded, spent
from csgpt.script.reader import Limits

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.csg.test_work import crossed_holes  # noqa: E402  (the test's drilled cube)


def timed(name: str, cells: list[Cell], quiet: bool = False) -> tuple[float, str]:
    """CPU seconds of the checks of a part and their answer (printed unless ``quiet``)."""
    clear_caches()
    start = time.process_time()
    try:
        with bounded("the part", MAX_WORK):
            check = check_part(cells)
            used = spent()
        answer = f"checked ({'valid' if check.valid else 'invalid'}), {used:,} units"
    except Exception as e:  # the refusal is the answer measured
        answer = f"refused: {type(e).__name__}: {str(e)[:90]}"
    seconds = time.process_time() - start
    if not quiet:
        print(f"{name:<44}{seconds:>9.2f} s  {answer}", flush=True)
    return seconds, answer


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--parts", type=Path, help="a csgpt convert folder: also time its largest parts")
    args = parser.parse_args()
    per_axis, most = MAX_CYLINDERS_PER_CELL // 3, Limits().max_cells
    print(f"budget {MAX_WORK:,} units; at most {MAX_CYLINDERS_PER_CELL} cylinders a cell, {most} cells a part\n")
    for cells, holes in ((5, 21), (5, per_axis), (20, per_axis), (100, per_axis), (most, per_axis), (most, 4)):
        timed(f"{cells} cells, {3 * holes} crossing holes each", [crossed_holes(holes, k) for k in range(cells)])
    if args.parts:
        from csgpt.script import read_script_file

        results = []
        for path in sorted(args.parts.glob("*.py")):
            part = read_script_file(path).part
            seconds, answer = timed(path.stem, list(part.cells), quiet=True)
            results.append((seconds, f"{path.stem} ({len(part)} cells)", answer))
        checked = sum(a.startswith("checked") for _, _, a in results)
        print(
            f"\n{args.parts}: {checked} of {len(results)} parts checked, "
            f"{min(r[0] for r in results):.4f} to {max(r[0] for r in results):.2f} s CPU; the slowest:"
        )
        for seconds, name, answer in sorted(results)[-5:]:
            print(f"{name:<44}{seconds:>9.2f} s  {answer}")


if __name__ == "__main__":
    main()
