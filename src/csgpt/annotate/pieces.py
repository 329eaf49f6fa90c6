"""The output of a pair read as pieces: simple shapes, their holes, and how they touch the rest.

What :mod:`csgpt.annotate.describe` puts into words, decided by exact geometry (:mod:`csgpt.csg`):

- *Pieces.* Each output cell is a piece; pieces that join face to face into one box (same
  cross-section, touching along the third axis) or one cylinder (coaxial, same radius, end to
  end) are merged, so a plate cut into tiles is one piece. Coaxial whole cylinders of different
  radii end to end make one stepped piece.
- *Holes.* A cylinder a cell lies outside of is a hole when its circle lies inside the cell's
  middle cross-section along its axis, a cutout when it crosses the outline there, and nothing
  when it takes nothing away. A hole is *through* when nothing of the whole part covers it just
  beyond either end of the cell, *blind* when one end is covered all over and the other not at
  all; any other hole is just a hole. A through hole coaxial with a whole cylinder is its bore.
- *Tilted cuts.* A piece of planes whose tilted planes cut its box (the box of all its planes)
  to about half of it or less (:data:`WEDGE`) is a *wedge*; otherwise each tilted plane that cuts the box is a
  *chamfer* when it takes at most :data:`CHAMFER` of the box away, else a *sloped face*. These
  shares are volumes of convex polytopes, exact (:func:`csgpt.csg.volume.cell_volume`). A piece with
  tilted cuts is never merged with another.
- *Touches.* How a piece touches what it is attached to: the input, and the output pieces
  larger than itself (a boss sits on a plate, not the plate under the boss). Across a z plane
  from above or below, across an x or y plane, across a plane perpendicular to its own cylinder
  (its end face), or on a cylinder, from inside or outside.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from csgpt.csg import tolerances
from csgpt.csg.aligned import AlignedCell, Circle, align
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.contact import contact_area
from csgpt.csg.surfaces import (
    AxisPlane,
    Plane,
    Surface,
    XCylinder,
    YCylinder,
    ZCylinder,
    axis_plane,
    coincide,
)
from csgpt.csg.volume import cell_volume, overlap_volume, slice_area
from csgpt.errors import CsgptError, GeometryError

__all__ = ["CHAMFER", "SAME", "WEDGE", "Piece", "contacts", "read_pieces", "solid_halfspaces"]

SAME = 1e-6
"""Relative tolerance on lengths, and on the share of a hole's end that is covered."""

WEDGE = 0.51
"""A piece of planes is a wedge when its tilted planes keep at most this share of its box: half,
as a box cut corner to corner keeps, with room for planes written to 6 decimals."""

CHAMFER = 0.2
"""A tilted plane is a chamfer when it takes at most this share of the piece's box away."""

_CYLINDERS = (XCylinder, YCylinder, ZCylinder)


@dataclass
class Piece:
    """One or more output cells that make one simple shape.

    Attributes:
        cells: indices of its cells among the output cells.
        shape: ``box`` (planes only), ``wedge`` (planes, tilted ones keeping at most
            :data:`WEDGE` of the box), ``cylinder`` (a whole circle, capped by two planes across
            its axis), ``stepped`` (coaxial cylinders end to end), ``partial`` (a circle its
            planes cut), or ``other``.
        lo, hi: its bounding box.
        circle: the cylinder it lies inside (``cylinder``, ``partial``; the first of ``stepped``).
        radii: the distinct radii of a ``stepped`` piece.
        holes: each cylinder it lies outside of that cuts it, and what that cylinder is:
            ``bore`` (coaxial, through), ``through``, ``blind``, ``hole`` or ``cutout``.
        volume: its exact volume (mm^3).
        touches: how it touches what it is attached to: ``top``, ``bottom``, ``side`` (across a
            plane), ``end`` (across a plane perpendicular to its cylinder), ``in``, ``around``.
        cuts: what each tilted plane that cuts a ``box`` piece is: ``chamfer`` or ``sloped face``.
    """

    cells: list[int]
    shape: str
    lo: list[float]
    hi: list[float]
    circle: Circle | None = None
    radii: tuple[float, ...] = ()
    holes: dict[Circle, str] = field(default_factory=dict)
    volume: float = 0.0
    touches: set[str] = field(default_factory=set)
    cuts: tuple[str, ...] = ()

    def size(self, axis: int) -> float:
        return self.hi[axis] - self.lo[axis]


def _close(a: float, b: float, scale: float) -> bool:
    return abs(a - b) <= max(tolerances.LENGTH, SAME * scale)


def _box_of(cell: AlignedCell) -> tuple[list[float], list[float]]:
    return [iv[0] for iv in cell.box], [iv[1] for iv in cell.box]


def _cylinders_cut_nothing(cell: Cell, aligned: AlignedCell) -> bool:
    """Whether the cell's planes make a finite box that the cylinders it lies inside do not cut."""
    if not all(math.isfinite(x) for iv in aligned.planes for x in iv):
        return False
    box = math.prod(hi - lo for lo, hi in aligned.planes)
    solid = Cell(tuple(h for h in cell.halfspaces if not (h.sense > 0 and _circle(h) is not None)))
    return _close(cell_volume(solid), box, box)


def _planes_cut_circle(cell: AlignedCell, c: Circle) -> bool:
    """Whether the cell's planes cut into the circle's cross-section."""
    u, v = (a for a in range(3) if a != c.axis)
    (u0, u1), (v0, v1) = cell.planes[u], cell.planes[v]
    scale = c.r
    return not (
        u0 <= c.cu - c.r + SAME * scale
        and c.cu + c.r - SAME * scale <= u1
        and v0 <= c.cv - c.r + SAME * scale
        and c.cv + c.r - SAME * scale <= v1
    )


def _tilted_piece(index: int, cell: Cell, aligned: AlignedCell, volume: float) -> Piece:
    """A piece of planes, some of them tilted: a wedge, or a box with chamfers and sloped faces.

    Its box is that of all its planes: with no cylinder it lies inside, the aligned cell's box.
    """
    axis_planes = [h for h in cell.halfspaces if isinstance(h.surface, AxisPlane)]
    tilted = [h for h in cell.halfspaces if isinstance(h.surface, Plane)]
    box = aligned.box
    lo, hi = _box_of(aligned)
    bounds = [Halfspace(axis_plane(k, lo[k]), 1) for k in range(3)] + [
        Halfspace(axis_plane(k, hi[k]), -1) for k in range(3)
    ]
    whole = math.prod(b - a for a, b in box)
    if cell_volume(Cell((*axis_planes, *bounds, *tilted))) <= WEDGE * whole:
        return Piece([index], "wedge", lo, hi, volume=volume)
    cuts = []
    for h in tilted:
        taken = whole - cell_volume(Cell((*bounds, h)))
        if taken > SAME * whole:
            cuts.append("chamfer" if taken <= CHAMFER * whole else "sloped face")
    return Piece([index], "box", lo, hi, volume=volume, cuts=tuple(cuts))


def _piece(index: int, cell: Cell) -> Piece:
    aligned = align(cell)
    lo, hi = _box_of(aligned)
    volume = cell_volume(cell)
    inside = list(dict.fromkeys(aligned.inside))
    if not inside and any(isinstance(s, Plane) for s in cell.surfaces):
        return _tilted_piece(index, cell, aligned, volume)
    if not inside or _cylinders_cut_nothing(cell, aligned):
        lo, hi = [iv[0] for iv in aligned.planes], [iv[1] for iv in aligned.planes]
        return Piece([index], "box", lo, hi, volume=volume)
    if len(inside) > 1 or not all(math.isfinite(x) for x in aligned.planes[inside[0].axis]):
        return Piece([index], "other", lo, hi, volume=volume)
    c = inside[0]
    if not _planes_cut_circle(aligned, c):
        return Piece([index], "cylinder", lo, hi, circle=c, volume=volume)
    return Piece([index], "partial", lo, hi, circle=c, volume=volume)


def _hole_relation(cell: Cell, hole: Circle) -> str:
    """``inside``, ``outside`` or ``crossing``: a cylinder the cell lies outside of, against the cell.

    ``outside``: it takes nothing away that the cell's other half-spaces leave. ``inside``: in
    the middle cross-section along its axis of the cell without any of its holes, the whole
    circle lies within the cell. ``crossing``: it cuts the outline there.
    """
    inside_hole = Halfspace(_CYLINDERS[hole.axis](hole.cu, hole.cv, hole.r), -1)
    others = tuple(h for h in cell.halfspaces if not (h.sense > 0 and _circle(h) == hole))
    if cell_volume(Cell((*others, inside_hole))) <= tolerances.VOLUME:
        return "outside"
    solid = tuple(h for h in cell.halfspaces if not (h.sense > 0 and _circle(h) is not None))
    lo, hi = align(Cell(solid)).box[hole.axis]
    area = slice_area(align(Cell((*solid, inside_hole))), hole.axis, 0.5 * (lo + hi))
    return "inside" if area >= math.pi * hole.r * hole.r * (1.0 - SAME) else "crossing"


def _circle(h: Halfspace) -> Circle | None:
    s = h.surface
    if isinstance(s, (XCylinder, YCylinder, ZCylinder)):
        return Circle(s.axis, *s.center, s.r)
    return None


def _end_cover(hole: Circle, at: float, upward: bool, others: Sequence[Cell]) -> float:
    """Share of a thin disc of the hole just beyond ``at`` (above when ``upward``) that other cells fill."""
    depth = max(1e-3, 1e-3 * hole.r)
    lo, hi = (at, at + depth) if upward else (at - depth, at)
    disc = Cell(
        (
            Halfspace(_CYLINDERS[hole.axis](hole.cu, hole.cv, hole.r), -1),
            Halfspace(axis_plane(hole.axis, lo), 1),
            Halfspace(axis_plane(hole.axis, hi), -1),
        )
    )
    full = math.pi * hole.r * hole.r * depth
    return sum(overlap_volume(disc, other) for other in others) / full


def _classify_holes(piece: Piece, cells: Sequence[Cell], offset: int) -> None:
    """What each cylinder that the piece's cells lie outside of is (see :class:`Piece`).

    ``cells`` are all cells of the part; the piece's cells are ``offset + piece.cells``.
    """
    holes: dict[Circle, str] = {}
    for i in piece.cells:
        cell = cells[offset + i]
        others = [c for k, c in enumerate(cells) if k != offset + i]
        aligned = align(cell)
        for hole in dict.fromkeys(aligned.outside):
            relation = _hole_relation(cell, hole)
            if relation == "outside":
                continue
            kind = "cutout"
            if relation == "inside":
                lo, hi = aligned.box[hole.axis]
                covered = [_end_cover(hole, lo, False, others), _end_cover(hole, hi, True, others)]
                if max(covered) <= SAME:
                    kind = "through"
                elif min(covered) <= SAME and max(covered) >= 1.0 - SAME:
                    kind = "blind"
                else:
                    kind = "hole"
                c = piece.circle
                coaxial = (
                    c is not None
                    and piece.shape == "cylinder"
                    and c.axis == hole.axis
                    and _close(c.cu, hole.cu, c.r)
                    and _close(c.cv, hole.cv, c.r)
                )
                if coaxial and kind == "through":
                    kind = "bore"
            if holes.get(hole, kind) != kind:  # one hole through merged cells: claim only what both agree on
                kind = "cutout" if "cutout" in (kind, holes[hole]) else "hole"
            holes[hole] = kind
    piece.holes = holes


def _merge(a: Piece, b: Piece) -> Piece | None:
    """The two pieces as one box or one cylinder, if they join face to face into one."""
    if a.shape != b.shape or a.shape not in ("box", "cylinder") or a.circle != b.circle or a.cuts or b.cuts:
        return None
    scale = max(max(a.size(k), b.size(k)) for k in range(3))
    differ = [k for k in range(3) if not (_close(a.lo[k], b.lo[k], scale) and _close(a.hi[k], b.hi[k], scale))]
    if len(differ) != 1:
        return None
    k = differ[0]
    if a.circle is not None and k != a.circle.axis:
        return None
    if not (_close(a.hi[k], b.lo[k], scale) or _close(b.hi[k], a.lo[k], scale)):
        return None
    lo = [min(x, y) for x, y in zip(a.lo, b.lo)]
    hi = [max(x, y) for x, y in zip(a.hi, b.hi)]
    return Piece(a.cells + b.cells, a.shape, lo, hi, a.circle, volume=a.volume + b.volume)


def _merged(pieces: list[Piece]) -> list[Piece]:
    joined = True
    while joined:
        joined = False
        for i in range(len(pieces)):
            for j in range(i + 1, len(pieces)):
                m = _merge(pieces[i], pieces[j])
                if m is not None:
                    pieces[i] = m
                    del pieces[j]
                    joined = True
                    break
            if joined:
                break
    return pieces


def _coaxial(a: Circle, b: Circle) -> bool:
    scale = max(a.r, b.r)
    return a.axis == b.axis and _close(a.cu, b.cu, scale) and _close(a.cv, b.cv, scale)


def _chained(pieces: list[Piece]) -> list[Piece]:
    """Whole cylinders that meet end to end on one axis, joined into stepped pieces."""
    links: dict[int, set[int]] = {i: set() for i in range(len(pieces))}
    for i, a in enumerate(pieces):
        for j, b in enumerate(pieces[:i]):
            if a.shape == b.shape == "cylinder" and a.circle and b.circle and _coaxial(a.circle, b.circle):
                k = a.circle.axis
                length = max(a.hi[k], b.hi[k]) - min(a.lo[k], b.lo[k])
                if _close(a.hi[k], b.lo[k], length) or _close(b.hi[k], a.lo[k], length):
                    links[i].add(j)
                    links[j].add(i)
    out: list[Piece] = []
    placed: set[int] = set()
    for i in range(len(pieces)):
        if i in placed:
            continue
        group, todo = [], [i]
        while todo:
            j = todo.pop()
            if j not in placed:
                placed.add(j)
                group.append(pieces[j])
                todo.extend(links[j])
        if len(group) == 1:
            out.append(group[0])
            continue
        holes: dict[Circle, str] = {}
        for p in group:
            for circle, kind in p.holes.items():
                holes[circle] = kind if holes.get(circle, kind) == kind else "hole"
        if not all("bore" in p.holes.values() for p in group):
            holes = {c: ("hole" if k == "bore" else k) for c, k in holes.items()}
        radii: list[float] = []
        for p in group:
            assert p.circle is not None
            if not any(_close(p.circle.r, r, p.circle.r) for r in radii):
                radii.append(p.circle.r)
        out.append(
            Piece(
                sorted(c for p in group for c in p.cells),
                "stepped",
                [min(p.lo[k] for p in group) for k in range(3)],
                [max(p.hi[k] for p in group) for k in range(3)],
                group[0].circle,
                tuple(radii),
                holes,
                sum(p.volume for p in group),
            )
        )
    return out


def contacts(a: Cell, b: Cell, axis: int | None) -> set[str]:
    """How cell ``a`` touches cell ``b``; ``axis`` is the axis of ``a``'s cylinder, if any."""
    total = contact_area(a, b)
    if total <= tolerances.AREA:
        return set()
    found: set[str] = set()
    planes = 0.0
    seen: list[Surface] = []
    for ha in a.halfspaces:
        s = ha.surface
        if not isinstance(s, AxisPlane) or any(coincide(ha.surface, t) for t in seen):
            continue
        if not any(hb.sense != ha.sense and coincide(hb.surface, ha.surface) for hb in b.halfspaces):
            continue
        seen.append(ha.surface)
        rest = tuple(h for h in a.halfspaces + b.halfspaces if not coincide(h.surface, ha.surface))
        area = slice_area(align(Cell(rest)), s.axis, s.offset)
        if area <= tolerances.AREA:
            continue
        planes += area
        if axis is not None and s.axis == axis:
            found.add("end")
        if s.axis == 2:
            found.add("top" if ha.sense > 0 else "bottom")
        else:
            found.add("side")
    if total - planes > tolerances.AREA:
        for ha in a.halfspaces:
            for hb in b.halfspaces:
                if ha.sense != hb.sense and not isinstance(ha.surface, AxisPlane) and coincide(ha.surface, hb.surface):
                    found.add("in" if ha.sense < 0 else "around")
    return found


def solid_halfspaces(piece: Piece) -> list[Halfspace]:
    """The piece's bounding planes and its cylinder, without its holes (one cell)."""
    assert piece.circle is not None
    c = piece.circle
    halfspaces = [Halfspace(_CYLINDERS[c.axis](c.cu, c.cv, c.r), -1)]
    for k in range(3):
        halfspaces += [Halfspace(axis_plane(k, piece.lo[k]), 1), Halfspace(axis_plane(k, piece.hi[k]), -1)]
    return halfspaces


def read_pieces(input_cells: Sequence[Cell], output_cells: Sequence[Cell]) -> list[Piece]:
    """The output's pieces, largest first, with their holes and how each touches what it is attached to.

    Raises:
        CsgptError: the output has no cell of positive volume.
        GeometryError: an output cell is unbounded.
        UnsupportedSurfaceError: a cell has a general (tilted) cylinder.
    """
    cells = (*input_cells, *output_cells)
    n_in = len(input_cells)
    pieces: list[Piece] = []
    for i, cell in enumerate(output_cells):
        volume = cell_volume(cell)
        if math.isinf(volume):
            raise GeometryError(f"output cell C{n_in + i + 1} is unbounded")
        if volume > tolerances.VOLUME:
            pieces.append(_piece(i, cell))
    if not pieces:
        raise CsgptError("the output has no cell of positive volume: nothing to describe")
    pieces = _merged(pieces)
    for piece in pieces:
        _classify_holes(piece, cells, n_in)
    pieces = _chained(pieces)
    pieces.sort(key=lambda p: (-p.volume, min(p.cells)))
    for rank, piece in enumerate(pieces):
        base = list(input_cells) + [output_cells[i] for bigger in pieces[:rank] for i in bigger.cells]
        axis = piece.circle.axis if piece.circle is not None and piece.shape in ("cylinder", "stepped") else None
        for i in piece.cells:
            for other in base:
                piece.touches |= contacts(output_cells[i], other, axis)
    return pieces
