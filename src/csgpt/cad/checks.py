"""The general part check: the exact checks of the core, or the CAD kernel's where the core has none.

The core checks planes of any direction (GEOUNED's auxiliary planes among them) and
axis-parallel cylinders; cells with other surfaces are checked on the CAD kernel instead
(:class:`KernelCells`): each cell's solid once, kept for every later check, and only the pairs
whose boxes meet. The kernel's solids also serve the conversion itself (cutting cells at the
part's box, finding their open sides, repairs).

OCCT's booleans slip now and then on tangent geometry, and then they slip big: a cell's solid
comes out empty, or a face goes missing (a chord plane through the point where a cylinder
touches a plane, on ABC part 00008422, empties a cell of 173 mm^3). So every solid's volume is
refereed by a sampled estimate from the cell's own exact point test
(:func:`csgpt.cad.reference.monte_carlo_volume`); a solid that the estimate rules out is built
again another way (its planes first, then the reference's variants of order and seam) until
one stands, and a cell that no build of the kernel matches is an error, never a guess. The
kernel's full reference (:mod:`csgpt.cad.reference`) outvotes slips with several builds of
every solid; a conversion cannot afford that for every cell and pair, and the estimate catches
the slips that matter.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Sequence
from typing import Any, NamedTuple

from csgpt.csg import tolerances
from csgpt.csg.cells import Cell
from csgpt.csg.checks import Pair, PartCheck, check_part, components
from csgpt.csg.surfaces import AxisCylinder
from csgpt.csg.volume import cell_volume
from csgpt.errors import GeometryError

__all__ = ["CELL_SAMPLES", "PAIR_SAMPLES", "PLAUSIBLE", "KernelCells", "cell_volumes", "check_cells", "open_sides"]

CELL_SAMPLES = 100_000
"""Points of the sampled volume that referees each cell's solid (about 10 ms a cell)."""

PAIR_SAMPLES = 20_000
"""Points of the sampled volume that referees the overlap of two cells whose boxes meet."""

PLAUSIBLE = 5.0
"""A kernel volume stands when it lies within this many standard errors of the sampled one
(plus the volume tolerance): a correct solid fails that about once in two million."""


class _Built(NamedTuple):
    shape: Any  # the solid, cut at the world box
    volume: float  # inf when the solid reaches the world box
    box: Any  # its bounding box


class KernelCells:
    """Cells as solids of the CAD kernel in one world box, each built once, refereed, and kept.

    Args:
        cells: cells whose surfaces set the world box; every cell measured later must have its
            surfaces within their range (as the cells closed by the part's box and the pieces
            of a repair do), or its boundedness is misjudged.
    """

    def __init__(self, cells: Iterable[Cell]) -> None:
        from csgpt.cad.solids import world_box

        self.world = world_box(cells)
        self._built: dict[Cell, _Built] = {}
        self._shared: dict[tuple[Cell, Cell], float] = {}

    def _builds(self, cell: Cell) -> Iterator[Any]:
        """The cell's solid, built the default way first and then the other ways, one at a time."""
        from csgpt.cad.reference import VARIANTS
        from csgpt.cad.solids import cell_solid, common, cut

        yield cell_solid(cell, self.world)
        planes = tuple(h for h in cell.halfspaces if not isinstance(h.surface, AxisCylinder))
        if planes and len(planes) < len(cell.halfspaces):
            shape = cell_solid(Cell(planes), self.world)
            for h in cell.halfspaces:
                if isinstance(h.surface, AxisCylinder):
                    one = cell_solid(Cell((h if h.sense < 0 else -h,)), self.world)
                    shape = common(shape, one) if h.sense < 0 else cut(shape, one)
            yield shape
        for reverse, seam in VARIANTS[1:]:
            yield cell_solid(Cell(cell.halfspaces[::-1]) if reverse else cell, self.world, seam_angle=seam)

    def _build(self, cell: Cell) -> _Built:
        from OCP.Bnd import Bnd_Box
        from OCP.BRepBndLib import BRepBndLib

        from csgpt.cad.reference import monte_carlo_volume
        from csgpt.cad.solids import reaches_world, shape_volume

        estimate, sigma = monte_carlo_volume(cell, self.world, CELL_SAMPLES)
        measured = []
        for shape in self._builds(cell):
            volume = shape_volume(shape)
            if abs(volume - estimate) <= PLAUSIBLE * sigma + tolerances.VOLUME:
                box = Bnd_Box()
                BRepBndLib.Add_s(shape, box)
                return _Built(shape, volume if not reaches_world(shape, self.world) else math.inf, box)
            measured.append(volume)
        raise GeometryError(
            f"the CAD kernel built {cell} with volumes {[f'{v:.6g}' for v in measured]} mm^3, "
            f"none near its sampled volume {estimate:.6g} +- {sigma:.2g} mm^3"
        )

    def _get(self, cell: Cell) -> _Built:
        if cell not in self._built:
            self._built[cell] = self._build(cell)
        return self._built[cell]

    def solid(self, cell: Cell) -> Any:
        """The cell's solid, cut at the world box.

        Raises:
            GeometryError: no build of the kernel matches the cell's sampled volume.
        """
        return self._get(cell).shape

    def volume(self, cell: Cell) -> float:
        """The cell's volume in mm^3, ``inf`` when it is unbounded.

        Raises:
            GeometryError: no build of the kernel matches the cell's sampled volume.
        """
        return self._get(cell).volume

    def overlap(self, a: Cell, b: Cell) -> float:
        """The volume two cells share, refereed like a cell's (the solid of ``a & b`` where the two disagree).

        Raises:
            GeometryError: no build of the kernel matches the sampled volume.
        """
        from csgpt.cad.reference import monte_carlo_volume
        from csgpt.cad.solids import common, shape_volume

        first, second = self._get(a), self._get(b)
        if first.box.IsVoid() or second.box.IsVoid() or first.box.IsOut(second.box):
            return 0.0
        if (a, b) not in self._shared:
            shared = shape_volume(common(first.shape, second.shape))
            estimate, sigma = monte_carlo_volume(a & b, self.world, PAIR_SAMPLES)
            if abs(shared - estimate) > PLAUSIBLE * sigma + tolerances.VOLUME:
                shared = self.volume(a & b)
            self._shared[a, b] = shared
        return self._shared[a, b]

    def check(self, cells: Sequence[Cell], contacts: bool = True) -> PartCheck:
        """Volumes, boundedness, overlaps and (when asked) contacts of the cells.

        Without ``contacts`` (the slower half of the check) the report has none, and its
        components join only cells that overlap.

        Raises:
            GeometryError: the kernel's solids or overlaps cannot be told.
        """
        from csgpt.cad.solids import fuse, shape_area

        volumes = tuple(self.volume(c) for c in cells)
        bounded = tuple(not math.isinf(v) for v in volumes)
        areas: dict[int, float] = {}
        overlaps: dict[Pair, float] = {}
        touching: dict[Pair, float] = {}
        for i in range(len(cells)):
            for j in range(i + 1, len(cells)):
                a, b = self._get(cells[i]), self._get(cells[j])
                if a.box.IsVoid() or b.box.IsVoid() or a.box.IsOut(b.box):
                    continue
                shared = self.overlap(cells[i], cells[j])
                if shared > tolerances.VOLUME:
                    overlaps[i, j] = shared
                    continue
                if not contacts:
                    continue
                for k in (i, j):
                    if k not in areas:
                        areas[k] = shape_area(self.solid(cells[k]))
                area = 0.5 * (areas[i] + areas[j] - shape_area(fuse(a.shape, b.shape)))
                if area > tolerances.AREA:
                    touching[i, j] = area
        groups = components(len(cells), list(overlaps) + list(touching))
        return PartCheck(volumes, bounded, overlaps, touching, tuple(tuple(g) for g in groups))


def cell_volumes(cells: Sequence[Cell], kernel: KernelCells | None = None) -> list[float]:
    """Each cell's volume (``inf`` when unbounded): the core's where it can, the kernel's elsewhere.

    Raises:
        GeometryError: the kernel cannot tell a cell's volume.
    """

    volumes = [cell_volume(c) if c.core_supported else math.nan for c in cells]
    if any(math.isnan(v) for v in volumes):
        kernel = KernelCells(cells) if kernel is None else kernel
        volumes = [kernel.volume(c) if math.isnan(v) else v for c, v in zip(cells, volumes)]
    return volumes


def open_sides(cells: Sequence[Cell], kernel: KernelCells | None = None) -> list[list[tuple[int, bool]]]:
    """For each cell, the (axis, low side) pairs along which its solid runs out to the world box.

    Raises:
        GeometryError: the kernel cannot tell a cell's solid.
    """
    from OCP.Bnd import Bnd_Box
    from OCP.BRepBndLib import BRepBndLib

    from csgpt.cad.solids import is_void

    kernel = KernelCells(cells) if kernel is None else kernel
    world = kernel.world
    sides = []
    for c in cells:
        solid = kernel.solid(c)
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


def check_cells(cells: Sequence[Cell], kernel: KernelCells | None = None, contacts: bool = True) -> PartCheck:
    """Volumes, boundedness, overlaps and contacts of the cells, by the fastest exact route.

    Args:
        cells: the cells.
        kernel: solids already built for these cells (the kernel route keeps them), if any.
        contacts: whether to measure contacts on the kernel route (see :meth:`KernelCells.check`).

    Raises:
        GeometryError: the kernel cannot tell a cell's solid or an overlap.
    """
    if all(c.core_supported for c in cells):
        return check_part(cells)
    return (KernelCells(cells) if kernel is None else kernel).check(cells, contacts)
