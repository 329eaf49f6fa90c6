"""The geometry checks of :mod:`csgpt.csg` again, on exact solids of the CAD kernel.

Slow but independent of the fast path: what the tests hold the fast checks to. Every number
comes from the kernel's boolean operations and integration; the verdicts use the same
tolerances as the fast path (:mod:`csgpt.csg.tolerances`).

- a cell's volume is its solid's, and ``inf`` when the solid reaches the world box;
- two cells overlap by the volume of the solid of their intersection cell ``a & b`` (the same set
  as the kernel's ``Common`` of their two solids, built by the same steps as every cell);
- two cells that do not overlap share a patch of area ``(area(A) + area(B) - area(A | B)) / 2``:
  fusing them removes the patch from both boundaries. A patch of an unbounded cell is cut at
  the world box, so its area is finite here where the fast path says ``inf``. Cells that
  overlap by less than the volume tolerance can share faces from the same side (a sliver
  along a cylinder tangent to a plane); the formula counts those, the fast path does not.

OCCT's booleans go wrong now and then on tangent geometry, and then they go wrong big: a face
or a whole solid goes missing, or an intersection edge comes out with a wide tolerance and the
volume off in the sixth digit. Which of these happens depends on the order of the operations
and on where the cylinders' seams lie, so every number is measured in runs that alternate the
order of the half-spaces and move the seams (:data:`VARIANTS`):

1. two *sharp* runs (every edge within :data:`SHARP`) of opposite orders that agree decide;
2. failing that, the sharp runs decide if there are two or more and they all agree;
3. failing that, for a volume, the runs that a Monte Carlo estimate from the cell's own point
   test cannot rule out decide, if they agree within :data:`SPREAD`;
4. failing that, the median of all runs, if most runs lie within :data:`SPREAD` of it (the
   kernel is only good to about 1e-5 on some crossings of cylinders of equal radius), or if
   no run exceeds the check's tolerance;
5. failing that, the kernel cannot tell, and the check raises :class:`GeometryError`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import cache

import numpy as np
from OCP.TopoDS import TopoDS_Shape

from csgpt.cad.solids import (
    World,
    cell_solid,
    fuse,
    plane_box,
    reaches_world,
    shape_area,
    shape_tolerance,
    shape_volume,
    world_box,
)
from csgpt.csg import tolerances
from csgpt.csg.cells import Cell, Part
from csgpt.csg.checks import Pair, PartCheck, components
from csgpt.csg.surfaces import AxisCylinder, other_axes
from csgpt.errors import GeometryError

__all__ = [
    "AGREEMENT",
    "MONTE_CARLO_POINTS",
    "SHARP",
    "SPREAD",
    "VARIANTS",
    "monte_carlo_volume",
    "reference_bounded",
    "reference_check_part",
    "reference_contact_area",
    "reference_overlap_volume",
    "reference_touching",
    "reference_volume",
]

VARIANTS = ((False, 1.0), (True, 2.0), (False, 2.5), (True, 3.5), (False, 4.0), (True, 5.5))
"""How each kernel run builds a solid: (half-spaces in reverse order, seam angle in radians)."""

AGREEMENT = 1e-7
"""Two runs agree when their numbers differ by at most this, relative (or the volume tolerance, absolute)."""

SPREAD = 1e-3
"""When no two runs agree, their median still stands if every run lies this close to it, relative."""

MONTE_CARLO_POINTS = 200_000
"""Points sampled to tell apart runs of the kernel that disagree on a volume."""

SHARP = 1e-6
"""A run is sharp when no edge of the shapes it measured has a wider tolerance than this (mm)."""

Run = tuple[float, float]
"""What one kernel run measured: the number, and the widest tolerance of the shapes it used."""


def _near(a: float, b: float, relative: float) -> bool:
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= max(tolerances.VOLUME, relative * max(abs(a), abs(b)))


def _agree(a: float, b: float) -> bool:
    return _near(a, b, AGREEMENT)


def _median(values: list[float]) -> float:
    return sorted(values)[len(values) // 2]


def _settled(values: list[float], threshold: float) -> float | None:
    """The median of the runs, when most of them lie within :data:`SPREAD` of it or none exceeds ``threshold``."""
    median = _median(values)
    close = sum(_near(v, median, SPREAD) for v in values)
    return median if 2 * close > len(values) or all(v <= threshold for v in values) else None


def monte_carlo_volume(cell: Cell, world: World, points: int = MONTE_CARLO_POINTS) -> tuple[float, float]:
    """A sampled estimate of the cell's volume within the world box, and its standard error.

    The points are drawn with a fixed seed, so the estimate is the same on every call.
    """
    box = np.array(plane_box(cell, world), dtype=float)
    for h in cell.halfspaces:
        if h.sense < 0 and isinstance(h.surface, AxisCylinder):
            for axis, centre in zip(other_axes(h.surface.axis), h.surface.center):
                box[axis] = max(box[axis][0], centre - h.surface.r), min(box[axis][1], centre + h.surface.r)
    if np.any(box[:, 1] <= box[:, 0]):
        return 0.0, 0.0
    samples = np.random.default_rng(0).uniform(box[:, 0], box[:, 1], size=(points, 3))
    share = float(np.mean(cell.contains(samples)))
    size = float(np.prod(box[:, 1] - box[:, 0]))
    return share * size, size * math.sqrt(max(share * (1.0 - share), 1.0 / points) / points)


def _consensus(
    measure: Callable[[int], Run],
    what: str,
    threshold: float,
    estimate: Callable[[], tuple[float, float]] | None = None,
) -> float:
    """The number the runs of ``measure`` settle on (see the module's docstring).

    Raises:
        GeometryError: the runs do not settle.
    """
    runs: list[tuple[float, float, bool]] = []
    for variant, (reverse, _) in enumerate(VARIANTS):
        value, tolerance = measure(variant)
        sharp = tolerance <= SHARP
        if sharp and any(t <= SHARP and r != reverse and _agree(value, v) for v, t, r in runs):
            return value
        runs.append((value, tolerance, reverse))
    sharp_values = [v for v, t, _ in runs if t <= SHARP]
    if len(sharp_values) >= 2 and all(_agree(v, sharp_values[0]) for v in sharp_values):
        return sharp_values[0]
    values = [v for v, _, _ in runs]
    if estimate is not None and all(math.isfinite(v) for v in values):
        mean, sigma = estimate()
        plausible = [v for v in values if abs(v - mean) <= 5.0 * sigma + tolerances.VOLUME]
        if plausible and all(_near(v, _median(plausible), SPREAD) for v in plausible):
            return _median(plausible)
    settled = _settled(values, threshold)
    if settled is None:
        raise GeometryError(f"the CAD kernel measured {what} as {values} in runs that do not agree")
    return settled


class _Kernel:
    """The solids of some cells in one world box, built on demand per variant and kept."""

    def __init__(self, cells: Sequence[Cell]) -> None:
        self.cells = tuple(cells)
        self.world: World = world_box(self.cells)
        self.solid = cache(self._solid)
        self.area = cache(lambda i, variant: shape_area(self.solid(i, variant)))

    def _build(self, cell: Cell, variant: int) -> TopoDS_Shape:
        reverse, seam = VARIANTS[variant]
        return cell_solid(Cell(cell.halfspaces[::-1]) if reverse else cell, self.world, seam_angle=seam)

    def _solid(self, i: int, variant: int) -> TopoDS_Shape:
        return self._build(self.cells[i], variant)

    def _measure(self, shape: TopoDS_Shape) -> Run:
        volume = math.inf if reaches_world(shape, self.world) else shape_volume(shape)
        return volume, shape_tolerance(shape)

    def volume(self, i: int) -> float:
        cell = self.cells[i]
        return _consensus(
            lambda variant: self._measure(self.solid(i, variant)),
            f"the volume of cell {i}",
            tolerances.VOLUME,
            lambda: monte_carlo_volume(cell, self.world),
        )

    def overlap(self, i: int, j: int) -> float:
        shared = self.cells[i] & self.cells[j]
        return _consensus(
            lambda variant: self._measure(self._build(shared, variant)),
            f"the overlap of cells {i}, {j}",
            tolerances.VOLUME,
            lambda: monte_carlo_volume(shared, self.world),
        )

    def contact(self, i: int, j: int) -> float:
        def measure(variant: int) -> Run:
            a, b = self.solid(i, variant), self.solid(j, variant)
            union = fuse(a, b)
            area = 0.5 * (self.area(i, variant) + self.area(j, variant) - shape_area(union))
            return area, max(shape_tolerance(a), shape_tolerance(b), shape_tolerance(union))

        return _consensus(measure, f"the contact area of cells {i}, {j}", tolerances.AREA)


def reference_volume(cell: Cell) -> float:
    """The cell's volume in mm^3; ``math.inf`` when it is unbounded.

    Raises:
        UnsupportedSurfaceError: the cell has a general plane or cylinder.
        GeometryError: the kernel failed a boolean operation, or its runs do not agree.
    """
    return _Kernel([cell]).volume(0)


def reference_bounded(cell: Cell) -> bool:
    """Whether the cell's solid stays away from the world box (an empty cell is bounded)."""
    return reference_volume(cell) < math.inf


def reference_overlap_volume(a: Cell, b: Cell) -> float:
    """The volume the two cells share (``inf`` when it is unbounded)."""
    return _Kernel([a, b]).overlap(0, 1)


def reference_contact_area(a: Cell, b: Cell) -> float:
    """Area of the patch two cells that do not overlap share (meaningless for cells that overlap)."""
    return _Kernel([a, b]).contact(0, 1)


def reference_touching(a: Cell, b: Cell) -> bool:
    """Whether two cells overlap or share a patch of positive area."""
    kernel = _Kernel([a, b])
    return kernel.overlap(0, 1) > tolerances.VOLUME or kernel.contact(0, 1) > tolerances.AREA


def reference_check_part(part: Part | Sequence[Cell]) -> PartCheck:
    """Every check of :func:`csgpt.csg.checks.check_part`, on the kernel, for every pair of cells.

    Contacts are measured only between cells that do not overlap (an overlap joins them already).

    Raises:
        UnsupportedSurfaceError: a cell has a general plane or cylinder.
        GeometryError: the kernel failed a boolean operation, or its runs do not agree.
    """
    kernel = _Kernel(part.cells if isinstance(part, Part) else part)
    n = len(kernel.cells)
    volumes = tuple(kernel.volume(i) for i in range(n))
    overlaps: dict[Pair, float] = {}
    contacts: dict[Pair, float] = {}
    for i in range(n):
        for j in range(i + 1, n):
            shared = kernel.overlap(i, j)
            if shared > tolerances.VOLUME:
                overlaps[i, j] = shared
                continue
            area = kernel.contact(i, j)
            if area > tolerances.AREA:
                contacts[i, j] = area
    groups = components(n, list(overlaps) + list(contacts))
    bounded = tuple(v < math.inf for v in volumes)
    return PartCheck(volumes, bounded, overlaps, contacts, tuple(tuple(g) for g in groups))
