"""Verifying a conversion: the exact checks of the core, or the CAD kernel's where the core has none.

GEOUNED sometimes leaves auxiliary planes that are not axis-aligned; the core does not model
those, so cells with them are checked on the CAD kernel instead: each cell's solid once, and
only the pairs whose boxes meet. (The kernel's full reference, :mod:`csgpt.cad.reference`,
builds every solid in several ways to outvote the kernel's rare slips; a conversion cannot
afford that per pair, and the total-volume comparison catches a slip that matters.)
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from csgpt.csg import tolerances
from csgpt.csg.cells import Cell
from csgpt.csg.checks import Pair, PartCheck, check_part, components

__all__ = ["cell_volumes", "check_cells", "open_sides"]


def _kernel_check(cells: Sequence[Cell]) -> PartCheck:
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    from csgpt.cad.solids import cell_solid, common, fuse, reaches_world, shape_area, shape_volume, world_box

    world = world_box(cells)
    solids = [cell_solid(c, world) for c in cells]
    bounded = tuple(not reaches_world(s, world) for s in solids)
    volumes = tuple(shape_volume(s) if b else math.inf for s, b in zip(solids, bounded))
    areas = [shape_area(s) for s in solids]
    boxes = []
    for s in solids:
        box = Bnd_Box()
        BRepBndLib.Add_s(s, box)
        boxes.append(box)
    overlaps: dict[Pair, float] = {}
    contacts: dict[Pair, float] = {}
    for i in range(len(cells)):
        for j in range(i + 1, len(cells)):
            if boxes[i].IsVoid() or boxes[j].IsVoid() or boxes[i].IsOut(boxes[j]):
                continue
            shared = shape_volume(common(solids[i], solids[j]))
            if shared > tolerances.VOLUME:
                overlaps[i, j] = shared
                continue
            area = 0.5 * (areas[i] + areas[j] - shape_area(fuse(solids[i], solids[j])))
            if area > tolerances.AREA:
                contacts[i, j] = area
    groups = components(len(cells), list(overlaps) + list(contacts))
    return PartCheck(volumes, bounded, overlaps, contacts, tuple(tuple(g) for g in groups))


def cell_volumes(cells: Sequence[Cell]) -> list[float]:
    """Each cell's volume (``inf`` when unbounded): the core's where it can, the kernel's elsewhere."""
    from csgpt.csg.volume import cell_volume

    volumes = [cell_volume(c) if c.is_axis_aligned else math.nan for c in cells]
    if any(math.isnan(v) for v in volumes):
        from csgpt.cad.solids import cell_solid, reaches_world, shape_volume, world_box

        world = world_box(cells)
        for i, c in enumerate(cells):
            if math.isnan(volumes[i]):
                solid = cell_solid(c, world)
                volumes[i] = math.inf if reaches_world(solid, world) else shape_volume(solid)
    return volumes


def open_sides(cells: Sequence[Cell]) -> list[list[tuple[int, bool]]]:
    """For each cell, the (axis, low side) pairs along which its solid runs out to the world box."""
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    from csgpt.cad.solids import cell_solid, is_void, world_box

    world = world_box(cells)
    sides = []
    for c in cells:
        solid = cell_solid(c, world)
        found: list[tuple[int, bool]] = []
        if not is_void(solid):
            box = Bnd_Box()
            BRepBndLib.Add_s(solid, box, False)
            low, high = box.CornerMin(), box.CornerMax()
            for axis, (a, b) in enumerate(zip((low.X(), low.Y(), low.Z()), (high.X(), high.Y(), high.Z()))):
                if a <= world[axis][0] + 1.0:
                    found.append((axis, True))
                if b >= world[axis][1] - 1.0:
                    found.append((axis, False))
        sides.append(found)
    return sides


def check_cells(cells: Sequence[Cell]) -> PartCheck:
    """Volumes, boundedness, overlaps and contacts of the cells, by the fastest exact route."""
    if all(c.is_axis_aligned for c in cells):
        return check_part(cells)
    return _kernel_check(cells)
