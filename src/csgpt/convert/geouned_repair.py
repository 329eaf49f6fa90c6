"""Repairing GEOUNED's cells where the CAD solid proves them wrong.

Each repair changes cells only where the CAD kernel shows what the material is; the converter
then verifies the repaired cells like any others (no overlap, total volume within tolerance),
so a repair that guessed wrong is rejected, never written.

- **Tangent continuations.** A convex cylinder face that runs into a flat face tangentially
  (a half-round edge, ABC part 00002196) can stay in one piece of GEOUNED's decomposition
  with its flat continuation. GEOUNED writes such a piece as the inside of the cylinder, which
  cuts away the corner between the cylinder and the flat face beyond the line where they
  touch (208 mm^3 of a 676 mm^3 piece there). The corner is the cell's other half-spaces,
  outside the cylinder, beyond the plane through the axis at that line; it joins the part as
  a cell of its own where points sampled in it all lie in the CAD solid and no other cell
  holds it already.
- **Overlapping solids.** A STEP file may hold solids that overlap (a pin pressed into a
  bore, ABC part 00509745). GEOUNED converts each solid on its own, so their cells overlap
  where the solids do. The part is the union of the solids: where cells of two different
  solids overlap, one is cut by the other into disjoint cells (``a`` less ``b`` is
  ``a & b1 & ... & b(k-1) & ~bk`` over the half-spaces ``bk`` of ``b``), and the cells are
  held to the union's volume. Cells of one solid that overlap are never cut: that is
  GEOUNED's error, and the part is rejected for it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from csgpt.cad.checks import KernelCells, cell_volumes, check_cells
from csgpt.csg import tolerances
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import AxisCylinder, AxisPlane, axis_plane, other_axes

__all__ = ["TANGENT", "continue_tangent_faces", "inside_solid", "separate_solids"]

TANGENT = 1e-5
"""How close (mm) a plane must come to a cylinder to touch it (both are snapped to 1e-6 mm)."""

PROOF_POINTS = 64
"""Points sampled in a corner that must all lie in the CAD solid before the corner becomes a cell."""


def _sample(cell: Cell, world: Any, count: int, tries: int = 200_000) -> np.ndarray:
    """Up to ``count`` points strictly inside the cell (a fixed seed: the same points every call)."""
    from csgpt.cad.solids import plane_box

    box = np.array(plane_box(cell, world), dtype=float)
    if np.any(box[:, 1] <= box[:, 0]):
        return np.empty((0, 3))
    points = np.random.default_rng(0).uniform(box[:, 0], box[:, 1], size=(tries, 3))
    return points[cell.contains(points)][:count]


def inside_solid(shape: Any, points: np.ndarray) -> bool:
    """Whether every point lies in (or on) one of the shape's solids."""
    from OCP.BRepClass3d import BRepClass3d_SolidClassifier
    from OCP.gp import gp_Pnt
    from OCP.TopAbs import TopAbs_IN, TopAbs_ON, TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer

    classifiers = []
    explorer = TopExp_Explorer(shape, TopAbs_SOLID)
    while explorer.More():
        classifiers.append(BRepClass3d_SolidClassifier(explorer.Current()))
        explorer.Next()
    for x, y, z in points:
        for classifier in classifiers:
            classifier.Perform(gp_Pnt(float(x), float(y), float(z)), tolerances.LENGTH)
            if classifier.State() in (TopAbs_IN, TopAbs_ON):
                break
        else:
            return False
    return True


def _corners(cell: Cell) -> list[Cell]:
    """The corners a cell may have lost beside a convex cylinder face tangent to one of its planes."""
    corners = []
    for q in cell.halfspaces:
        cylinder = q.surface
        if not (isinstance(cylinder, AxisCylinder) and q.sense < 0):
            continue
        rest = tuple(h for h in cell.halfspaces if h != q)
        axes = other_axes(cylinder.axis)
        for h in rest:
            plane = h.surface
            if not (isinstance(plane, AxisPlane) and plane.axis in axes):
                continue
            k = axes.index(plane.axis)
            centre = cylinder.center[k]
            # Tangent, with the cylinder on the cell's side of the plane.
            if abs(abs(plane.offset - centre) - cylinder.r) > TANGENT or h.sense * (centre - plane.offset) <= 0:
                continue
            along = axes[1 - k]  # the plane through the axis at the touching line is across this axis
            through = axis_plane(along, cylinder.center[1 - k])
            for side in (-1, 1):
                corners.append(Cell(rest + (-q, Halfspace(through, side))))
    return corners


def continue_tangent_faces(cells: Sequence[Cell], shape: Any, kernel: KernelCells) -> tuple[list[Cell], int]:
    """The cells with each lost corner that the CAD solid ``shape`` fills added after its cell.

    Returns:
        the cells, and how many corners were added.
    """
    out: list[Cell] = []
    corners: list[Cell] = []
    for cell in cells:
        out.append(cell)
        for corner in _corners(cell):
            if corner in cells or corner in corners:
                continue
            points = _sample(corner, kernel.world, PROOF_POINTS)
            if len(points) < PROOF_POINTS or not inside_solid(shape, points):
                continue
            if any(kernel.overlap(corner, other) > tolerances.VOLUME for other in (*cells, *corners)):
                continue  # the material is another cell's already
            out.append(corner)
            corners.append(corner)
    return out, len(corners)


def _less(a: Cell, b: Cell) -> list[Cell]:
    """``a`` less ``b`` as disjoint cells (some of them may be empty)."""
    pieces = []
    for k, h in enumerate(b.halfspaces):
        if h not in a.halfspaces:
            pieces.append(a & Cell(b.halfspaces[:k] + (-h,)))
    return pieces


def separate_solids(
    cells: Sequence[Cell], solids: Sequence[int], kernel: KernelCells, rounds: int = 20
) -> tuple[list[Cell], list[int], int]:
    """The cells with every overlap between cells of different solids cut out of one of the two.

    Args:
        cells: the cells.
        solids: for each cell, which CAD solid it comes from.
        kernel: the solids of the cells (pieces are added to it).
        rounds: most passes over the overlaps before giving up (the verification then rejects).

    Returns:
        the cells, which solid each comes from, and how many cells were cut.
    """
    cells, solids = list(cells), list(solids)
    cut = 0
    for _ in range(rounds):
        report = check_cells(cells, kernel, contacts=False)
        crossing = [(i, j) for i, j in report.overlaps if solids[i] != solids[j]]
        if not crossing:
            break
        replaced: dict[int, list[Cell]] = {}
        for i, j in crossing:
            if i in replaced or j in replaced:
                continue  # the next pass sees the pieces
            # Cut the cell with more half-spaces by the other: a less b has at most |b| pieces.
            victim, by = (i, j) if len(cells[i].halfspaces) >= len(cells[j].halfspaces) else (j, i)
            pieces = _less(cells[victim], cells[by])
            volumes = cell_volumes(pieces, kernel)
            replaced[victim] = [p for p, v in zip(pieces, volumes) if v > tolerances.VOLUME]
            cut += 1
        new_cells, new_solids = [], []
        for k, (c, s) in enumerate(zip(cells, solids)):
            for piece in replaced.get(k, [c]):
                new_cells.append(piece)
                new_solids.append(s)
        cells, solids = new_cells, new_solids
    return cells, solids, cut
