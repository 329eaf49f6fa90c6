"""Whether a completion built on a face stays on it, or reaches past the face's edges.

A designer who picks the top face of a box and asks for something on it expects a boss, a rib or
a block standing on that face, not a bar that runs past its end: the model, trained on GEOUNED's
cells of real parts (slices that run on past one another), writes both, and the likelier one is
often the bar. So where a completion is built on one face of an axis plane, the choice prefers
the candidates that stay within the face's footprint (:func:`csgpt.complete.best_of`).

The footprint is the union, across the plane, of the boxes of the input cells whose faces lie on
it on the input's side. GEOUNED cuts a face with an opening (an H-shaped plate, a slot's rim)
into such cells, so the union follows the opening: a block that bridges it reaches past the face.
Within one cell the box is lenient (a hole through that cell is inside its box). A completion
stays on the face when the boxes of all its cells lie within the union across the plane; its
overhang is how far a point of those boxes gets from the union, by the larger of its distances
along the two axes (for one rectangle: how far a box runs past its furthest edge).

A candidate that reaches past the face's outline (the rectangle around the union) can be cut
back to it (:meth:`Footprint.trim`): a plate that runs 2.5 mm past the top of a block becomes one
flush with its sides, as a designer draws it, and a wedge that runs on past the face ends at its
edge. A round cell is cut only where a plane across the face bounds it: a boss sliced flat at the
edge is no design.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass

import numpy as np

from csgpt.csg import tolerances
from csgpt.csg.aligned import axis_box
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import AxisCylinder, AxisPlane, axis_plane, other_axes

__all__ = ["Footprint", "footprint", "stays"]

Interval = tuple[float, float]
Rectangle = tuple[Interval, Interval]  # across the plane, along its two axes in order


def stays(overhang: float | None) -> bool:
    """Whether an overhang (see :meth:`Footprint.overhang`) is none: the cells stay on the face."""
    return overhang is not None and overhang <= tolerances.LENGTH


@dataclass(frozen=True)
class Footprint:
    """The rectangles a face covers across its plane (``axes``, the two axes in the plane): one
    per input cell with a face on it."""

    axes: tuple[int, int]
    patches: tuple[Rectangle, ...]

    def overhang(self, cells: Sequence[Cell]) -> float | None:
        """How far (mm) the cells' boxes reach past the face across the plane, 0.0 when they stay
        within it; None when a cell is one the boxes do not read (a general cylinder)."""
        if not all(c.core_supported for c in cells):
            return None
        worst = 0.0
        for cell in cells:
            box = axis_box(cell)
            worst = max(worst, _reach((box[self.axes[0]], box[self.axes[1]]), self.patches))
        return worst

    def holds(self, cells: Sequence[Cell]) -> bool:
        """Whether the cells stay on the face (see :meth:`overhang`)."""
        return stays(self.overhang(cells))

    def fits(self, cells: Sequence[Cell]) -> bool:
        """Whether the cells stay on the face, or do once cut back to it (see :meth:`trim`)."""
        if self.holds(cells):
            return True
        cut = self.trim(cells)
        return cut is not None and self.holds(cut)

    def trim(self, cells: Sequence[Cell]) -> tuple[Cell, ...] | None:
        """The cells cut back to the face's outline where they run past it: each plane across the
        face beyond the outline moved onto its edge, or the edge added where tilted planes bound
        a cell there; None when none runs past, or when a cell with a cylinder does and no plane
        across the face bounds it there."""
        if not all(c.core_supported for c in cells):
            return None
        cut = [self._trimmed(c) for c in cells]
        if any(c is None for c in cut) or all(c == old for c, old in zip(cut, cells, strict=True)):
            return None
        return tuple(c for c in cut if c is not None)

    def _trimmed(self, cell: Cell) -> Cell | None:
        """The cell cut back to the outline; None when it is round and runs past it on a side no
        plane across the face bounds."""
        box = axis_box(cell)
        round_ = any(isinstance(h.surface, AxisCylinder) and h.sense < 0 for h in cell.halfspaces)
        halfspaces = list(cell.halfspaces)
        for axis, (lo, hi) in zip(self.axes, self.outline, strict=True):
            for upper in (True, False):
                reach, edge = (box[axis][1], hi) if upper else (box[axis][0], lo)
                if (reach - edge if upper else edge - reach) <= tolerances.LENGTH:
                    continue
                planes = _planes(halfspaces, axis, upper)
                tightest = (min if upper else max)((offset for _, offset in planes), default=math.nan)
                if round_ and not abs(reach - tightest) <= tolerances.LENGTH:
                    return None  # a cylinder bounds it there, not a plane across the face
                moved = Halfspace(axis_plane(axis, edge), -1 if upper else 1)
                if not planes:  # tilted planes bound it there: the edge cuts them off
                    halfspaces.append(moved)
                    continue
                # the edge takes the place of the first plane it replaces, the others go
                first, rest = planes[0][0], {h for h, _ in planes[1:]}
                halfspaces = [moved if h == first else h for h in halfspaces if h not in rest]
        return Cell(tuple(halfspaces))

    @property
    def outline(self) -> Rectangle:
        """The rectangle around the face."""
        along = [[patch[i] for patch in self.patches] for i in (0, 1)]
        (x0, x1), (y0, y1) = ((min(lo for lo, _ in spans), max(hi for _, hi in spans)) for spans in along)
        return (x0, x1), (y0, y1)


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
    patches = []
    for cell in cells:
        if side not in cell.halfspaces:
            continue
        box = axis_box(cell)
        reach = box[plane.axis][1] if side.sense < 0 else box[plane.axis][0]
        if abs(reach - plane.offset) > tolerances.LENGTH:
            continue  # the cell takes the side but lies away from the plane: no face on it
        patch = (box[across[0]], box[across[1]])
        if all(math.isfinite(v) for interval in patch for v in interval):
            patches.append(patch)
    if not patches:
        return None
    return Footprint((across[0], across[1]), tuple(patches))


def _planes(halfspaces: Sequence[Halfspace], axis: int, upper: bool) -> list[tuple[Halfspace, float]]:
    """The half-spaces that bound a cell by a plane across ``axis`` from above (``upper``) or
    below, with the planes' offsets."""
    sense = -1 if upper else 1
    return [
        (h, h.surface.offset)
        for h in halfspaces
        if isinstance(h.surface, AxisPlane) and h.surface.axis == axis and h.sense == sense
    ]


def _reach(rect: Rectangle, patches: Sequence[Rectangle]) -> float:
    """The greatest distance (the larger of the two along the axes) from a point of ``rect`` to
    the nearest of ``patches``: 0.0 when they cover it."""
    if not all(math.isfinite(v) for interval in rect for v in interval):
        return math.inf
    p = np.array([[x0, x1, y0, y1] for (x0, x1), (y0, y1) in patches])
    if _covered(rect, p):
        return 0.0
    # The distance is a minimum over patches of piecewise-linear functions of x and of y, with
    # slopes -1, 0 and 1 that bend at the patches' edges; its greatest value over the rectangle
    # lies where x and y are each an end of the rectangle, an edge, or halfway from a patch's far
    # edge to another's near one.
    xs = _stops(rect[0], p[:, 0], p[:, 1])
    ys = _stops(rect[1], p[:, 2], p[:, 3])
    dy = np.maximum(np.maximum(p[:, 2] - ys[:, None], ys[:, None] - p[:, 3]), 0.0)  # (ys, patches)
    worst = 0.0
    for x in xs:
        dx = np.maximum(np.maximum(p[:, 0] - x, x - p[:, 1]), 0.0)  # (patches,)
        worst = max(worst, float(np.maximum(dx[None, :], dy).min(axis=1).max()))
    return worst


def _covered(rect: Rectangle, p: np.ndarray) -> bool:
    """Whether the patches (rows x0, x1, y0, y1) cover the rectangle: every piece between their
    edges has its middle in one of them."""
    xs = _cuts(rect[0], p[:, :2])
    ys = _cuts(rect[1], p[:, 2:])
    mx, my = (xs[1:] + xs[:-1]) / 2, (ys[1:] + ys[:-1]) / 2
    inside_x = (p[:, 0] <= mx[:, None]) & (mx[:, None] <= p[:, 1])  # (pieces along x, patches)
    inside_y = (p[:, 2] <= my[:, None]) & (my[:, None] <= p[:, 3])
    return bool((inside_x[:, None, :] & inside_y[None, :, :]).any(axis=2).all())


def _cuts(span: Interval, edges: np.ndarray) -> np.ndarray:
    """The ends of the span and the edges within it, in order."""
    lo, hi = span
    values = np.concatenate(([lo, hi], edges.ravel()))
    return np.unique(values[(values >= lo) & (values <= hi)])


def _stops(span: Interval, near: np.ndarray, far: np.ndarray) -> np.ndarray:
    """Where along one axis the greatest distance can lie (see :func:`_reach`)."""
    halfway = ((far[:, None] + near[None, :]) / 2).ravel()
    lo, hi = span
    values = np.concatenate(([lo, hi], near, far, halfway))
    return np.unique(values[(values >= lo) & (values <= hi)])
