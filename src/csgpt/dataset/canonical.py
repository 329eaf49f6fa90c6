"""Parts moved to the origin, and a signature that is equal for copies of one shape.

Two parts are duplicates when one is the other moved, uniformly scaled, or turned or mirrored
about the axes (the 48 symmetries of the cube). The signature puts a part at the origin, scales
its largest extent to 1, and takes the smallest canonical text over the 48 symmetries.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence

from csgpt.csg.aligned import bounding_box
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import parameters
from csgpt.csg.transform import AXIS_SYMMETRIES, map_cells
from csgpt.script.writer import DECIMALS

__all__ = ["at_origin", "shifted", "signature"]

SIGNATURE_DECIMALS = 6


def at_origin(cells: Sequence[Cell]) -> tuple[Cell, ...]:
    """The part moved so that its bounding box starts at the origin (numbers snapped to 6 decimals)."""
    lo, _ = bounding_box(cells)
    return shifted(cells, [-x for x in lo])


def shifted(cells: Sequence[Cell], shift: Sequence[float]) -> tuple[Cell, ...]:
    """The part moved by ``shift`` (numbers snapped to 6 decimals, as :func:`at_origin` snaps them)."""
    moved = map_cells(cells, shift=list(shift))
    return tuple(Cell(tuple(_snapped(h) for h in c.halfspaces)) for c in moved)


def _snapped(h: Halfspace) -> Halfspace:
    values = {k: round(v, DECIMALS) + 0.0 for k, v in parameters(h.surface).items()}
    return Halfspace(type(h.surface)(**values), h.sense)


def _text(cells: Sequence[Cell]) -> str:
    def cell_text(cell: Cell) -> str:
        terms = []
        for h in cell.canonical().halfspaces:
            values = ",".join(
                f"{round(v, SIGNATURE_DECIMALS) + 0.0:.{SIGNATURE_DECIMALS}f}" for v in parameters(h.surface).values()
            )
            terms.append(f"{'+' if h.sense > 0 else '-'}{type(h.surface).__name__}({values})")
        return "&".join(terms)

    return "|".join(sorted(cell_text(c) for c in cells))


def signature(cells: Sequence[Cell]) -> str:
    """A hash equal for parts that differ only by translation, uniform scale and axis symmetries."""
    lo, hi = bounding_box(cells)
    size = max(b - a for a, b in zip(lo, hi)) or 1.0
    texts = []
    for symmetry in AXIS_SYMMETRIES:
        mapped = map_cells(cells, symmetry, scale=1.0 / size)
        m_lo, _ = bounding_box(mapped)
        texts.append(_text(map_cells(mapped, shift=[-x + 0.0 for x in m_lo])))
    return hashlib.sha256(min(texts).encode()).hexdigest()[:16]
