"""Exact edits of converted parts, real ones among them: a feature's cell removed.

Any converted part gives edits that need no generator: remove one of its cells. The after part is
then exactly the before part without that cell, and every other cell is kept. A cell counts as a
feature to remove when it touches exactly one other cell (so the rest stays one piece) and is not
the part's largest cell (the body the features sit on). The instruction names the feature in the
words of a describer passed in (``describe(rest, [cell])``, such as
:func:`csgpt.annotate.describe.describe`: "cylindrical boss on top"), with its place where the
part has another removable cell described alike ("... at (20, 35, 10)": the centre of its box, in
the before part's frame). The rows have the columns of :mod:`csgpt.dataset.edits`; the family is
the part's source (``part``), the kind ``remove_cell`` and the parameter the cell's name.

The split is by the part id's hash, as the completion pairs' is, so a part is on the same side in both.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from csgpt.cad.checks import check_cells
from csgpt.csg.aligned import bounding_box
from csgpt.csg.cells import Cell
from csgpt.dataset.build import in_test_split
from csgpt.dataset.edits import EditRows
from csgpt.dataset.part_edits import edit_row, parts_to_edit
from csgpt.errors import CsgptError

__all__ = ["Describe", "removable_cells", "removal_rows"]

Describe = Callable[[Sequence[Cell], Sequence[Cell]], str]
"""A describer: the words for the output cells, placed against the input cells."""


def removable_cells(cells: Sequence[Cell]) -> list[int]:
    """The cells whose removal leaves the rest one piece: those touching exactly one other, but the largest.

    Raises:
        CsgptError: a cell is unbounded or empty, or two overlap.
    """
    report = check_cells(cells)
    if not report.cells_valid or not report.overlap_free:
        raise CsgptError("the part's cells are unbounded, empty or overlapping")
    degree = [0] * len(cells)
    for i, j in report.contacts:
        degree[i] += 1
        degree[j] += 1
    largest = max(range(len(cells)), key=lambda i: report.volumes[i])
    return [i for i in range(len(cells)) if degree[i] == 1 and i != largest]


def _hash(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def _centre(cell: Cell) -> str:
    lo, hi = bounding_box([cell])
    return "(" + ", ".join(f"{round((a + b) / 2, 1):g}" for a, b in zip(lo, hi)) + ")"


def _phrasings(words: str) -> tuple[str, ...]:
    return (f"remove the {words}", f"take off the {words}", f"delete the {words}")


def removal_rows(
    parts_dir: str | Path,
    describe: Describe,
    test_percent: int = 10,
    source: str = "part",
    *,
    max_cells: int | None = None,
    per_part: int | None = None,
) -> EditRows:
    """One row per removable cell of each converted part of ``parts_dir``; parts giving none, and why, in ``failed``.

    Args:
        max_cells: leave out parts of more cells (a model's context holds a part of so many).
        per_part: at most this many removals of one part (so that parts of many small features,
            such as connectors' pins, do not outnumber the rest), chosen by a hash of the part id
            and the cell.

    Raises:
        CsgptError: the folder has no manifest.
    """
    rows: dict[str, list[dict[str, Any]]] = {"train": [], "test": []}
    failed: list[dict[str, Any]] = []
    for pid, cells in parts_to_edit(parts_dir, max_cells, failed):
        try:
            removable = removable_cells(cells)
            if per_part is not None:
                removable = sorted(sorted(removable, key=lambda i: _hash(f"{pid}~{i}"))[:per_part])
            words = {i: describe([c for k, c in enumerate(cells) if k != i], [cells[i]]) for i in removable}
        except (CsgptError, ValueError, ArithmeticError) as e:
            failed.append({"edit_id": pid, "reason": f"{type(e).__name__}: {e}"})
            continue
        if not removable:
            failed.append({"edit_id": pid, "reason": "no cell touches one other cell alone: nothing to remove"})
        split = "test" if in_test_split(pid, test_percent) else "train"
        said = list(words.values())
        for i in removable:
            text = words[i] + (f" at {_centre(cells[i])}" if said.count(words[i]) > 1 else "")
            after = [c for k, c in enumerate(cells) if k != i]
            name = f"C{i + 1}"
            row = edit_row(
                f"{pid}~remove-{name}", pid, source, "remove_cell", name, cells, after, _phrasings(text), name
            )
            rows[split].append(row)
    return EditRows(rows, failed)
