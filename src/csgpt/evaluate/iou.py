"""Volumetric IoU of a completion against its ground truth, exact.

Both sides are unions of cells. The union's volume is taken by inclusion-exclusion over the
cells, extended only through subsets whose common part has positive volume (a subset that
shares nothing has supersets that share nothing), so disjoint cells cost one volume each and
cells that overlap one another are still exact. The intersection of two unions is the union of
the pairwise intersections of their cells, taken the same way.

- A completion cell that is unbounded makes the union infinite and the IoU 0 (the
  intersection with the bounded ground truth is finite).
- More than :data:`MAX_TERMS` terms (many cells that all overlap one another): no IoU.
- Cells with general cylinders: the CAD kernel's booleans (``csgpt[cad]``) in place of the core's.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from csgpt.csg import tolerances
from csgpt.csg.aligned import align
from csgpt.csg.cells import Cell
from csgpt.csg.contact import boxes_touch
from csgpt.csg.volume import cell_volume
from csgpt.errors import CsgptError, GeometryError

__all__ = ["MAX_TERMS", "Iou", "iou", "union_volume"]

MAX_TERMS = 4096
"""Most inclusion-exclusion terms one union volume may take before it gives up."""


@dataclass(frozen=True)
class Iou:
    """The IoU of a completion against its ground truth, or why there is none.

    Attributes:
        value: intersection over union in 0..1, or ``None``.
        reason: why ``value`` is ``None`` or 0 without any volume taken; empty otherwise.
        by: ``core`` (the exact CSG core) or ``kernel`` (the CAD kernel), or empty.
    """

    value: float | None
    reason: str = ""
    by: str = ""


def union_volume(cells: Sequence[Cell], max_terms: int = MAX_TERMS) -> float:
    """The volume of the union of cells (mm^3), ``inf`` when one of them is unbounded.

    Raises:
        GeometryError: more than ``max_terms`` inclusion-exclusion terms would be needed.
        UnsupportedSurfaceError: a cell has a general cylinder.
    """
    volumes = [cell_volume(c) for c in cells]
    if any(math.isinf(v) for v in volumes):
        return math.inf
    keep = [i for i, v in enumerate(volumes) if v > tolerances.VOLUME]
    aligned = {i: align(cells[i]) for i in keep}
    meets = {i: {j for j in keep if j > i and boxes_touch(aligned[i], aligned[j])} for i in keep}
    total = sum(volumes[i] for i in keep)
    level: list[tuple[tuple[int, ...], Cell]] = [((i,), cells[i]) for i in keep]
    terms, sign = len(level), -1.0
    while level:
        deeper: list[tuple[tuple[int, ...], Cell]] = []
        for members, common in level:
            for j in sorted(set.intersection(*(meets[i] for i in members))):  # j > every member
                shared = common & cells[j]
                volume = cell_volume(shared)
                terms += 1
                if terms > max_terms:
                    raise GeometryError(f"the union of {len(cells)} overlapping cells needs over {max_terms} terms")
                if volume > tolerances.VOLUME:
                    total += sign * volume
                    deeper.append(((*members, j), shared))
        level, sign = deeper, -sign
    return max(total, 0.0)


def _core_iou(generated: Sequence[Cell], truth: Sequence[Cell]) -> Iou:
    truth_volume = union_volume(truth)
    if math.isinf(truth_volume):
        return Iou(None, "a ground-truth cell is unbounded", "core")
    generated_volume = union_volume(generated)
    if math.isinf(generated_volume):
        return Iou(0.0, "a completion cell is unbounded", "core")
    truth_aligned = [align(b) for b in truth]
    pairs = []
    for a in generated:
        a_aligned = align(a)
        pairs += [a & b for b, b_aligned in zip(truth, truth_aligned) if boxes_touch(a_aligned, b_aligned)]
    shared = union_volume(pairs)
    union = generated_volume + truth_volume - shared
    if union <= tolerances.VOLUME:
        return Iou(None, "completion and ground truth are both empty", "core")
    return Iou(min(max(shared / union, 0.0), 1.0), "", "core")


def _kernel_iou(generated: Sequence[Cell], truth: Sequence[Cell]) -> Iou:
    try:
        from csgpt.cad.solids import cell_solid, common, fuse, part_solid, reaches_world, shape_volume, world_box
    except ImportError as e:
        return Iou(None, f"general cylinders need the CAD kernel (pip install 'csgpt[cad]'): {e}")
    world = world_box([*generated, *truth])
    if any(reaches_world(cell_solid(c, world), world) for c in truth):
        return Iou(None, "a ground-truth cell is unbounded", "kernel")
    if any(reaches_world(cell_solid(c, world), world) for c in generated):
        return Iou(0.0, "a completion cell is unbounded", "kernel")
    a, b = part_solid(generated, world), part_solid(truth, world)
    shared = shape_volume(common(a, b))
    union = shape_volume(fuse(a, b))
    if union <= tolerances.VOLUME:
        return Iou(None, "completion and ground truth are both empty", "kernel")
    return Iou(min(max(shared / union, 0.0), 1.0), "", "kernel")


def iou(generated: Sequence[Cell], truth: Sequence[Cell]) -> Iou:
    """The volumetric IoU of the union of ``generated`` against the union of ``truth``.

    Never raises for a bad completion: what stops the computation is the returned reason.
    """
    try:
        if all(c.core_supported for c in (*generated, *truth)):
            return _core_iou(generated, truth)
        return _kernel_iou(generated, truth)
    except CsgptError as e:
        return Iou(None, str(e))
