"""What the exact edits of converted parts share (:mod:`csgpt.dataset.removals`, :mod:`csgpt.dataset.holes`):
the parts of a folder small enough to edit, and the row of one edit.

Such an edit needs no generator: its after part is made from the before part's cells, so both are
in one frame (the before part's corner at the origin) and the cells kept are found by value.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from csgpt.csg.cells import Cell
from csgpt.dataset.canonical import at_origin
from csgpt.dataset.edits import kept_cells, training_columns
from csgpt.dataset.units import Skipped, load_parts
from csgpt.script import write_script

__all__ = ["edit_row", "parts_to_edit"]


def parts_to_edit(
    parts_dir: str | Path, max_cells: int | None, failed: list[dict[str, Any]]
) -> Iterator[tuple[str, tuple[Cell, ...]]]:
    """Each converted part of ``parts_dir`` (its id and cells, at the origin) of at most ``max_cells`` cells.

    A larger part, and one the folder could not give, is appended to ``failed`` with its reason
    (those the folder could not give, first, once all parts are read).

    Raises:
        CsgptError: the folder has no manifest.
    """
    skipped: list[Skipped] = []
    for pid, found in load_parts(parts_dir, skipped):
        cells = at_origin(found)
        if max_cells is not None and len(cells) > max_cells:
            failed.append({"edit_id": pid, "reason": f"more cells than {max_cells}: {len(cells)}"})
            continue
        yield pid, cells
    failed[:0] = [{"edit_id": s.part_id, "reason": s.reason} for s in skipped]


def edit_row(
    edit_id: str,
    pid: str,
    source: str,
    kind: str,
    parameter: str,
    before: Sequence[Cell],
    after: Sequence[Cell],
    instructions: Sequence[str],
    old: Any = None,
) -> dict[str, Any]:
    """The row (:data:`csgpt.dataset.edits.EDIT_COLUMNS`) of one edit of part ``pid`` of ``source``;
    ``old`` is what the edit names in the part before (JSON)."""
    kept = kept_cells(before, after)
    return {
        "edit_id": edit_id,
        "family": source,
        "kind": kind,
        "parameter": parameter,
        "old": json.dumps(old),
        "new": "null",
        "instruction": instructions[0],
        "instructions": list(instructions),
        "before": write_script(before),
        "after": write_script(after),
        "before_cells": len(before),
        "after_cells": len(after),
        "kept": [f"C{i + 1}" for i, _ in kept],
        "kept_as": [f"C{j + 1}" for _, j in kept],
        "params": json.dumps({"part_id": pid}),
        "before_part_id": pid,
        "after_part_id": "",
        **training_columns(before, after, kept, instructions[0]),
    }
