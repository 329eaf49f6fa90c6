"""Whether a completion built on a face stays on it, or reaches past the face's edges.

A designer who picks the top face of a box and asks for something on it expects a boss, a rib or
a block standing on that face, not a bar that runs past its end: the model, trained on GEOUNED's
cells of real parts (slices that run on past one another), writes both, and the likelier one is
often the bar. So where a completion is built on one face of an axis plane, the choice prefers
the candidates that stay within the face's footprint (:func:`csgpt.complete.best_of`).

The footprint is the box, across the plane, of the input cells whose faces lie on it on the
input's side: the face's own outline where it is a rectangle, its bounding rectangle otherwise
(a lenient bound for an L-shaped face). A completion stays on the face when the boxes of all its
cells lie within that rectangle across the plane; how far they reach past it is its overhang.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass

from csgpt.csg import tolerances
from csgpt.csg.aligned import axis_box
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import AxisPlane, other_axes

__all__ = ["Footprint", "footprint", "stays"]


def stays(overhang: float | None) -> bool:
    """Whether an overhang (see :meth:`Footprint.overhang`) is none: the cells stay on the face."""
    return overhang is not None and overhang <= tolerances.LENGTH


@dataclass(frozen=True)
class Footprint:
    """The rectangle a face covers across its plane: ``bounds`` by axis, the two axes in the plane."""

    bounds: dict[int, tuple[float, float]]

    def overhang(self, cells: Sequence[Cell]) -> float | None:
        """How far (mm) the cells' boxes reach past the rectangle across the plane, 0.0 when
        they stay within it; None when a cell is one the boxes do not read (a general cylinder)."""
        if not all(c.core_supported for c in cells):
            return None
        worst = 0.0
        for cell in cells:
            box = axis_box(cell)
            for axis, (lo, hi) in self.bounds.items():
                worst = max(worst, lo - box[axis][0], box[axis][1] - hi)
        return worst

    def holds(self, cells: Sequence[Cell]) -> bool:
        """Whether the cells stay on the face (see :meth:`overhang`)."""
        return stays(self.overhang(cells))


def footprint(cells: Sequence[Cell], closed: Collection[Halfspace]) -> Footprint | None:
    """The footprint of the one face a completion is built on: ``closed`` holds the input's side
    of each face (:func:`csgpt.script.reuse.input_sides`), ``cells`` the input's cells.

    None when the completion is built on no face, on more than one, on a face that is not an
    axis plane, or when no input cell shows a face on the plane, or one is not read by boxes.
    """
    if len(closed) != 1:
        return None
    (side,) = closed
    plane = side.surface
    if not isinstance(plane, AxisPlane) or not all(c.core_supported for c in cells):
        return None
    across = other_axes(plane.axis)
    lo = {a: math.inf for a in across}
    hi = {a: -math.inf for a in across}
    for cell in cells:
        if side not in cell.halfspaces:
            continue
        box = axis_box(cell)
        reach = box[plane.axis][1] if side.sense < 0 else box[plane.axis][0]
        if abs(reach - plane.offset) > tolerances.LENGTH:
            continue  # the cell takes the side but lies away from the plane: no face on it
        for a in across:
            lo[a], hi[a] = min(lo[a], box[a][0]), max(hi[a], box[a][1])
    if any(not (math.isfinite(lo[a]) and math.isfinite(hi[a])) for a in across):
        return None
    return Footprint({a: (lo[a], hi[a]) for a in across})
