"""Cross-sections, volumes and boundedness of cells of axis-aligned planes and cylinders.

A cell's cross-section perpendicular to an axis is a region of lines and circles (see
:mod:`csgpt.csg.area`, and :mod:`csgpt.csg.polygon` where tilted planes cut it). When every
cylinder of the cell runs along one axis and every tilted plane is parallel to it, the cell is
a prism along it and its volume is exact; otherwise the cross-section area is integrated
along the axis with the most cylinders, split where the cross-section changes shape
(:mod:`csgpt.csg.events` for the tilted planes).
"""

from __future__ import annotations

import math
from collections import Counter
from itertools import combinations

from csgpt.csg import tolerances
from csgpt.csg.aligned import AlignedCell, align, pruned
from csgpt.csg.area import Disc, Interval, region_area
from csgpt.csg.cells import Cell
from csgpt.csg.events import fixed_corners, tilted_events
from csgpt.csg.polygon import Line, polygon_region_area
from csgpt.csg.polytope import polytope_volume
from csgpt.csg.quadrature import integrate
from csgpt.csg.surfaces import other_axes
from csgpt.csg.work import spend

__all__ = ["cell_volume", "is_bounded", "is_empty", "overlap_volume", "slice_area"]

MAX_INCLUSION_EXCLUSION = 4
"""Most holes across the main axis that are taken out by inclusion-exclusion (2^n terms)."""


def slice_area(cell: AlignedCell, axis: int, t: float) -> float:
    """Area of the cell's cross-section by the plane ``coordinate[axis] = t`` (planes count closed)."""
    spend(1 + len(cell.inside) + len(cell.outside) + len(cell.tilted))
    lo, hi = cell.planes[axis]
    if t < lo - tolerances.LENGTH or t > hi + tolerances.LENGTH:
        return 0.0
    u_axis, v_axis = other_axes(axis)
    bounds = {u_axis: list(cell.planes[u_axis]), v_axis: list(cell.planes[v_axis])}
    bands: dict[int, list[Interval]] = {u_axis: [], v_axis: []}
    discs: list[Disc] = []
    holes: list[Disc] = []
    for inside, circles in ((True, cell.inside), (False, cell.outside)):
        for c in circles:
            if c.axis == axis:
                (discs if inside else holes).append((c.cu, c.cv, c.r))
                continue
            # A cylinder across the slicing axis cuts the slice in a band on the third axis.
            band_axis = v_axis if c.axis == u_axis else u_axis
            w2 = c.r * c.r - (t - c.centre_on(axis)) ** 2
            centre = c.centre_on(band_axis)
            if inside:
                if w2 <= 0.0:
                    return 0.0
                w = math.sqrt(w2)
                bounds[band_axis][0] = max(bounds[band_axis][0], centre - w)
                bounds[band_axis][1] = min(bounds[band_axis][1], centre + w)
            elif w2 > 0.0:
                w = math.sqrt(w2)
                bands[band_axis].append((centre - w, centre + w))
    u = (bounds[u_axis][0], bounds[u_axis][1])
    v = (bounds[v_axis][0], bounds[v_axis][1])
    if cell.tilted:
        lines: list[Line] = [(h.n[u_axis], h.n[v_axis], h.d - h.n[axis] * t) for h in cell.tilted]
        return polygon_region_area(u, v, lines, discs, holes, bands[u_axis], bands[v_axis])
    return region_area(u, v, discs, holes, bands[u_axis], bands[v_axis])


def _extent(cell: AlignedCell, axis: int) -> tuple[float, float]:
    """The range of every position along ``axis`` where the cell's cross-sections may change shape."""
    lo, hi = cell.extent(axis)
    events = tilted_events(cell, axis) if cell.tilted else ()
    if not events:
        return lo, hi
    if not any(math.isfinite(v) for v in cell.planes[axis]) and not any(c.axis != axis for c in cell.cylinders):
        lo, hi = events[0], events[-1]  # extent() found nothing on this axis and said (0, 0)
    return min(lo, events[0]), max(hi, events[-1])


def _far_slice_is_empty(cell: AlignedCell, axis: int, upward: bool) -> bool:
    lo, hi = _extent(cell, axis)
    t = hi + 1.0 if upward else lo - 1.0
    return slice_area(cell, axis, t) <= tolerances.AREA


def _is_bounded(cell: AlignedCell) -> bool:
    box = cell.box
    if any(lo > hi for lo, hi in box):
        return True  # empty
    for axis, (lo, hi) in enumerate(box):
        if hi == math.inf and not _far_slice_is_empty(cell, axis, upward=True):
            return False
        if lo == -math.inf and not _far_slice_is_empty(cell, axis, upward=False):
            return False
    return True


def is_bounded(cell: Cell) -> bool:
    """Whether the cell has finite volume (an empty cell is bounded)."""
    return _is_bounded(align(cell))


def _range(cell: AlignedCell, axis: int) -> tuple[float, float]:
    """Where along ``axis`` a bounded cell can have volume: its box, cut to its surfaces' extent."""
    lo, hi = cell.box[axis]
    e0, e1 = _extent(cell, axis)
    return (lo if math.isfinite(lo) else e0 - 1.0), (hi if math.isfinite(hi) else e1 + 1.0)


def _breakpoints(cell: AlignedCell, axis: int) -> list[float]:
    """Where along ``axis`` the cross-section changes shape (a band opens, or an edge meets an edge)."""
    u_axis, v_axis = other_axes(axis)
    points: list[float] = []
    corners = fixed_corners(cell, axis) if cell.tilted else ()
    for c in cell.cylinders:
        if c.axis == axis:
            continue
        band_axis = v_axis if c.axis == u_axis else u_axis
        ca, cb = c.centre_on(axis), c.centre_on(band_axis)
        points += [ca - c.r, ca + c.r]
        critical = [x for x in cell.planes[band_axis] if math.isfinite(x)]
        for d in cell.cylinders:
            if d.axis == axis:
                centre = d.cu if band_axis == u_axis else d.cv
                critical += [centre - d.r, centre + d.r]
            elif d.axis != c.axis:
                critical.append(d.centre_on(band_axis))
        critical += [corner[0 if band_axis == u_axis else 1] for corner in corners]
        for x in critical:
            h2 = c.r * c.r - (x - cb) ** 2
            if h2 >= 0.0:
                points += [ca - math.sqrt(h2), ca + math.sqrt(h2)]
    return points + list(tilted_events(cell, axis)) if cell.tilted else points


def _is_prism(cell: AlignedCell, axis: int, holes_across: bool = False) -> bool:
    """Whether every cross-section across ``axis`` is the same: every cylinder and tilted plane parallel
    to it (with ``holes_across``, outside cylinders across it are let be: inclusion-exclusion takes them)."""
    cylinders = cell.inside if holes_across else cell.cylinders
    return all(c.axis == axis for c in cylinders) and all(t.n[axis] == 0.0 for t in cell.tilted)


def _slicing_axis(cell: AlignedCell) -> tuple[int, bool]:
    """The axis to slice along, and whether the cell is a prism along it.

    A prism first; then an axis along which the cell is a prism but for holes across it (few
    enough for inclusion-exclusion); then, for a cell inside cylinders of two axes, the third;
    then the axis with the fewest features that move from slice to slice: bands of cylinders
    across it, and lines of tilted planes that lean along it (which cost more: the corners they
    make move too).
    """
    counts = Counter(c.axis for c in cell.cylinders)
    order = [axis for axis, _ in counts.most_common()] + [a for a in (2, 0, 1) if a not in counts]
    for axis in order:
        if _is_prism(cell, axis):
            return axis, True
    for axis in order:
        across = sum(c.axis != axis for c in cell.outside)
        if across <= MAX_INCLUSION_EXCLUSION and _is_prism(cell, axis, holes_across=True):
            return axis, False

    if not cell.outside and len(counts) > 1:
        # Inside cylinders of several axes (where two holes cross): across the third axis each
        # cross-section is a rectangle whose sides move, with no arc to integrate around.
        for axis in (a for a in (2, 0, 1) if a not in counts):
            if all(t.n[axis] == 0.0 for t in cell.tilted):
                return axis, False

    def moving(axis: int) -> float:
        bands = sum(c.axis != axis for c in cell.cylinders)
        return bands + 1.5 * sum(t.n[axis] != 0.0 for t in cell.tilted)

    return min(order, key=moving), False


def _is_flat(cell: AlignedCell) -> bool:
    """Whether two of the cell's half-spaces leave it no thickness: both sides of one tilted plane
    (or of two parallel ones closer than the length tolerance), or inside and outside one cylinder.

    Two cells that face each other over a surface meet in such a cell, so this settles most
    overlaps of a part's cells without a slice.
    """
    for i, a in enumerate(cell.tilted):
        for b in cell.tilted[i + 1 :]:
            if all(abs(x + y) <= 1e-12 for x, y in zip(a.n, b.n)) and a.d + b.d <= tolerances.LENGTH:
                return True
    return any(c in cell.outside for c in cell.inside)


def _volume(cell: AlignedCell) -> float:
    cell = pruned(cell)
    if _is_flat(cell):
        return 0.0
    if any(hi - lo <= tolerances.LENGTH for lo, hi in cell.box):
        return 0.0
    if not _is_bounded(cell):
        return math.inf
    axis, prism = _slicing_axis(cell)
    lo, hi = _range(cell, axis)
    if prism:  # every cross-section is the same
        return slice_area(cell, axis, 0.5 * (lo + hi)) * (hi - lo)
    if not cell.cylinders:  # a polytope with tilted faces: exact from its corners
        return polytope_volume(cell.rows)
    across = tuple(c for c in cell.outside if c.axis != axis)
    if not across and not cell.inside and cell.tilted and len(cell.outside) <= MAX_INCLUSION_EXCLUSION:
        across = cell.outside  # a polytope with holes: the holes by inclusion-exclusion, the rest exact
    if across and len(across) <= MAX_INCLUSION_EXCLUSION:
        # Holes across the main axis, by inclusion-exclusion: the cell without them is often a
        # prism, and each hole's share is cut to the hole's small box.
        base = AlignedCell(cell.planes, cell.inside, tuple(c for c in cell.outside if c not in across), cell.tilted)
        if _is_bounded(base):
            total = 0.0
            for k in range(len(across) + 1):
                for holes in combinations(across, k):
                    total += (-1) ** k * _volume(
                        AlignedCell(base.planes, base.inside + holes, base.outside, base.tilted)
                    )
            return max(total, 0.0)
    return integrate(lambda t: slice_area(cell, axis, t), lo, hi, _breakpoints(cell, axis))


def cell_volume(cell: Cell) -> float:
    """The cell's volume in mm^3; ``math.inf`` when it is unbounded.

    Raises:
        UnsupportedSurfaceError: the cell has a general cylinder.
    """
    return _volume(align(cell))


def is_empty(cell: Cell) -> bool:
    """Whether the cell has no volume."""
    return cell_volume(cell) <= tolerances.VOLUME


def overlap_volume(a: Cell, b: Cell) -> float:
    """The volume two cells share."""
    return cell_volume(a & b)
