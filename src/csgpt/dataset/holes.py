"""Exact edits of converted parts' holes and pins, real parts among them: one made wider or narrower, or moved.

A hole is an axis-aligned cylinder that every cell using it keeps outside (``+S``: the material
around a bore, a drilled hole); a pin one that every cell using it keeps inside (``-S``: a
connector's pin, a round boss). Giving that one surface new numbers is an edit that needs no
generator and names one feature: the cells that use the cylinder change with it and every other
cell is kept exactly. For each, the edits tried are its diameter made larger or smaller, and its
axis moved along one of the two directions across it (which way: drawn by a hash), each by the
first of :data:`STEPS` that leaves a valid part (cells bounded and non-empty, none overlapping, one
piece; a move also keeps the part's volume, so a hole is not moved into an edge). The rows have
the columns of :mod:`csgpt.dataset.edits`; their answers are changes
(:func:`csgpt.script.edits.change_answer`). The family is the part's source, the kind
``resize_hole``, ``move_hole``, ``resize_pin`` or ``move_pin`` (:data:`HOLE_KINDS`).

The split is by the part id's hash, as the completion pairs' and the removals' are.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

from csgpt.cad.checks import check_cells
from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import Surface, XCylinder, YCylinder, ZCylinder
from csgpt.dataset.build import in_test_split
from csgpt.dataset.edits import EditRows
from csgpt.dataset.part_edits import edit_row, parts_to_edit
from csgpt.errors import CsgptError
from csgpt.script import read_script, write_script
from csgpt.script.writer import DECIMALS, format_number

__all__ = ["HOLE_KINDS", "hole_edits", "hole_rows", "holes"]

HOLE_KINDS = ("resize_hole", "move_hole", "resize_pin", "move_pin")

STEPS = (0.5, 1.0, 2.0, 0.2, 0.1)
"""The sizes of an edit tried, in millimetres: of a diameter, or of a move (a connector's pins are
a few tenths of a millimetre across)."""
ACROSS: dict[type, tuple[str, str]] = {ZCylinder: ("x0", "y0"), YCylinder: ("x0", "z0"), XCylinder: ("y0", "z0")}
"""The numbers that place each axis-aligned cylinder's axis: the two directions across it."""


def holes(cells: tuple[Cell, ...]) -> list[tuple[Surface, str]]:
    """The part's holes and pins, in order of first use: each cylinder and its word, ``hole`` or ``pin``.

    A cylinder that some cells keep inside and others outside is neither (it splits material);
    holes (or pins) on one axis, which an instruction could not tell apart, are left out.
    """
    senses: dict[Surface, set[int]] = {}
    for cell in cells:
        for h in cell.halfspaces:
            if type(h.surface) in ACROSS:
                senses.setdefault(h.surface, set()).add(h.sense)
    found = [(s, "hole" if used == {1} else "pin") for s, used in senses.items() if len(used) == 1]
    said = [(word, _place(s)) for s, word in found]
    return [(s, word) for (s, word), place in zip(found, said) if said.count(place) == 1]


def _place(hole: Surface) -> str:
    return "(" + ", ".join(f"{k[0]}={format_number(getattr(hole, k))}" for k in ACROSS[type(hole)]) + ")"


def _phrasings(word: str, hole: Surface, step: float, sign: int, key: str) -> tuple[str, ...]:
    at, mm = f"the {word} at {_place(hole)}", f"{step:g} mm"
    if key == "r":
        wider = "wider" if sign > 0 else "narrower"
        more = "increase" if sign > 0 else "reduce"
        return (f"make {at} {mm} {wider}", f"{more} the diameter of {at} by {mm}", f"make {at} {mm} {wider} across")
    axis = f"{'+' if sign > 0 else '-'}{key[0]}"
    to = _place(replace(hole, **{key: getattr(hole, key) + sign * step}))
    return (f"move {at} {mm} along {axis}", f"shift {at} by {mm} in {axis}", f"move {at} to {to}")


def _sound(cells: tuple[Cell, ...], volume: float | None = None) -> bool:
    """Whether the cells are a valid part, and of ``volume`` (to a millionth) when one is given."""
    report = check_cells(cells)
    same = volume is None or math.isclose(sum(report.volumes), volume, rel_tol=1e-6)
    return report.cells_valid and report.overlap_free and report.connected and same


def hole_edits(cells: tuple[Cell, ...], seed: str) -> Iterator[tuple[str, str, tuple[Cell, ...], tuple[str, ...]]]:
    """Each sound edit of each hole and pin: its kind, its parameter (``S4.r``), the cells after it, its phrasings.

    Per cylinder, one diameter edit and one move are tried, each at the first of :data:`STEPS`
    that leaves a sound part (larger or smaller, along which direction, and from which step on:
    drawn from ``seed`` and the cylinder).
    """
    names = {s: n for n, s in read_script(write_script(cells)).names.items()}
    volume = sum(check_cells(cells).volumes)
    for hole, word in holes(cells):
        draw = int(hashlib.sha256(f"{seed}~{hole}".encode()).hexdigest(), 16)
        across = ACROSS[type(hole)][draw >> 1 & 1]
        for kind, parameter, way in (
            (f"resize_{word}", "r", 1 if draw & 1 else -1),
            (f"move_{word}", across, 1 if draw >> 2 & 1 else -1),
        ):
            old = getattr(hole, parameter)
            start = (draw >> 3) % len(STEPS)
            for step in STEPS[start:] + STEPS[:start]:
                value = round(old + way * (step / 2 if parameter == "r" else step), DECIMALS)
                if parameter == "r" and value <= 0.2 * old:
                    continue  # too narrow a hole to be one
                new = {hole: replace(hole, **{parameter: value})}
                after = tuple(c.with_surfaces(new) for c in cells)
                try:
                    # a move keeps the material: a hole moved into the part's edge, or a pin into its body, is no move
                    sound = _sound(after, None if parameter == "r" else volume)
                except (CsgptError, ValueError, ArithmeticError):
                    sound = False
                if sound:
                    yield kind, f"{names[hole]}.{parameter}", after, _phrasings(word, hole, step, way, parameter)
                    break


def hole_rows(
    parts_dir: str | Path,
    test_percent: int = 10,
    source: str = "part",
    *,
    max_cells: int | None = None,
    per_part: int | None = None,
) -> EditRows:
    """The hole edits of each converted part of ``parts_dir`` as edit rows; parts giving none, and why, in ``failed``.

    Args:
        max_cells: leave out parts of more cells (a model's context holds a part of so many).
        per_part: at most this many edits of one part, chosen by a hash of the part id and the edit.

    Raises:
        CsgptError: the folder has no manifest.
    """
    rows: dict[str, list[dict[str, Any]]] = {"train": [], "test": []}
    failed: list[dict[str, Any]] = []
    for pid, cells in parts_to_edit(parts_dir, max_cells, failed):
        try:
            edits = list(hole_edits(cells, pid))
        except (CsgptError, ValueError, ArithmeticError) as e:
            failed.append({"edit_id": pid, "reason": f"{type(e).__name__}: {e}"})
            continue
        if not edits:
            failed.append({"edit_id": pid, "reason": "no hole or pin that can be made wider, narrower or moved"})
        if per_part is not None:
            edits = sorted(edits, key=lambda e: hashlib.sha256(f"{pid}~{e[1]}".encode()).hexdigest())[:per_part]
        split = "test" if in_test_split(pid, test_percent) else "train"
        for kind, parameter, after, instructions in edits:
            edit_id = f"{pid}~{kind}-{parameter}"
            rows[split].append(edit_row(edit_id, pid, source, kind, parameter, cells, after, instructions))
    return EditRows(rows, failed)
