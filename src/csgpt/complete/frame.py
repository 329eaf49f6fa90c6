"""The model's frame: a prompt turned so that the face to build on is its top, scaled and moved to the origin.

The model was trained on parts at the origin, most of them 20 to 100 mm across and built on
from above. A part a user brings is built on at any face, and may be 10 mm across (MFCAD's
blocks) or 300: under a bottom face the model would have to write coordinates below zero, which
no training part has, and on a 10 mm block it writes a plate 60 mm high. So the box that stands
for a part too long to prompt (:func:`csgpt.complete.inputs.face_envelope`) is prompted in a
frame of its own: the face's outward normal turned to +z, the box scaled by a power of two so
that the face is about :data:`SIZE` across, and moved to the origin, a whole number of mm deep
below the face (:func:`standing_box`). The candidates are checked
there against the whole part in the same frame, and the answer is mapped back: the part's own
surfaces to themselves exactly, new ones through the inverse map. In the frame the planes are
rounded as the script format writes them (6 decimals), so that the prompt, written and read
again, is the frame's box to the last bit (the move after scaling may change a last bit).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from csgpt.csg import shapes
from csgpt.csg.aligned import bounding_box
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import AxisPlane, Surface, other_axes
from csgpt.csg.transform import Symmetry, map_cells
from csgpt.script.writer import DECIMALS, canonical_surface

__all__ = ["SIZE", "Frame", "face_frame", "face_scale", "in_axis_order", "standing_box", "whole_sides"]

SIZE = 40.0
"""The longest side, in mm, that the face to build on is scaled to in the frame (to within a
factor of 1.4): the plain box of examples/simple/ is 40 mm long, and the synthetic families'
parts 20 to 100."""
MOST_DOUBLINGS = 5
"""The frame scales by at most 2**5 either way."""


@dataclass(frozen=True)
class Frame:
    """``p -> scale * symmetry(p) + shift`` (:func:`csgpt.csg.transform.map_cells`), for one part.

    Attributes:
        symmetry: the axis permutation and signs.
        scale: a power of two.
        shift: the move after scaling.
        part: the part's cells, as given.
        inside: the same cells in the frame.
    """

    symmetry: Symmetry
    scale: float
    shift: tuple[float, float, float]
    part: tuple[Cell, ...] = field(repr=False)
    inside: tuple[Cell, ...] = field(init=False, repr=False)
    _known: dict[Halfspace, Halfspace] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "inside", self.into(self.part))
        known: dict[Halfspace, Halfspace] = {}  # each half-space of the part in the frame, to the part's own
        for cell, image in zip(self.part, self.inside):
            for h, h_image in zip(cell.halfspaces, image.halfspaces):
                known[h_image], known[-h_image] = h, -h
        object.__setattr__(self, "_known", known)

    def image(self, surface: Surface) -> Surface:
        """The surface in the frame."""
        ((h, *_),) = (c.halfspaces for c in self.into([Cell((Halfspace(surface, 1),))]))
        return h.surface

    def into(self, cells: Sequence[Cell]) -> tuple[Cell, ...]:
        """The cells in the frame, their planes as the script format writes them (see the module's docstring)."""
        mapped = map_cells(cells, self.symmetry, self.shift, self.scale)
        return tuple(Cell(tuple(_rounded(h) for h in c.halfspaces)) for c in mapped)

    def back(self, cells: Sequence[Cell]) -> tuple[Cell, ...]:
        """Cells of the frame, mapped back: a half-space of the part's to that half-space, others by the inverse map."""
        known = self._known
        perm, signs = self.symmetry
        inverse_perm, inverse_signs = [0, 0, 0], [1, 1, 1]
        for axis in range(3):
            inverse_perm[perm[axis]], inverse_signs[perm[axis]] = axis, signs[axis]
        inverse: Symmetry = (tuple(inverse_perm), tuple(inverse_signs))  # type: ignore[assignment]
        back_shift = [-signs[i] * self.shift[perm[i]] / self.scale for i in range(3)]
        out = []
        for cell in cells:
            halfspaces = []
            for h in cell.halfspaces:
                if h in known:
                    halfspaces.append(known[h])
                else:
                    (mapped,) = map_cells([Cell((h,))], inverse, back_shift, 1 / self.scale)
                    halfspaces.append(mapped.halfspaces[0])
            out.append(Cell(tuple(halfspaces)))
        return tuple(out)


def in_axis_order(cell: Cell) -> Cell:
    """The cell with its planes first, in x, y, z order and lowest first, as the training parts
    wrote a box: a turned cell keeps the order of the cell it came from."""
    planes = [
        (h.surface.axis, h.surface.offset, k) for k, h in enumerate(cell.halfspaces) if isinstance(h.surface, AxisPlane)
    ]
    first = [cell.halfspaces[k] for *_, k in sorted(planes)]
    return Cell((*first, *(h for h in cell.halfspaces if not isinstance(h.surface, AxisPlane))))


def _rounded(h: Halfspace) -> Halfspace:
    """The half-space with its plane as the script format writes it (a cylinder as it is: no prompt holds one)."""
    if isinstance(h.surface, AxisPlane):
        return Halfspace(type(h.surface)(round(h.surface.offset, DECIMALS) + 0.0), h.sense)  # + 0.0: no -0.0
    surface, flip = canonical_surface(h.surface)
    return Halfspace(surface, 1 if h.sense * flip > 0 else -1)


def face_frame(box: Cell, face: Halfspace, part: Sequence[Cell], scale: float | None = None) -> Frame:
    """The frame in which ``face`` (a side plane of ``box``, its half-space on the box's side) is
    the top of the box, that face is about :data:`SIZE` across (or the box is scaled by
    ``scale``) and the box starts at the origin."""
    assert isinstance(face.surface, AxisPlane)
    up = face.surface.axis
    u, v = other_axes(up)
    perm = [0, 0, 0]
    perm[u], perm[v], perm[up] = 0, 1, 2
    signs = [1, 1, 1]
    signs[up] = 1 if face.sense < 0 else -1  # the box below its top face: z < top
    if scale is None:
        scale = face_scale(box, face)
    symmetry: Symmetry = (tuple(perm), tuple(signs))  # type: ignore[assignment]
    (turned,) = map_cells([box], symmetry, (0.0, 0.0, 0.0), scale)
    t_lo, _ = bounding_box([turned])
    return Frame(symmetry, scale, (-t_lo[0], -t_lo[1], -t_lo[2]), tuple(part))


def face_scale(box: Cell, face: Halfspace) -> float:
    """The power of two that makes ``face`` (a side plane of ``box``) about :data:`SIZE` across."""
    assert isinstance(face.surface, AxisPlane)
    lo, hi = bounding_box([box])
    longest = max(hi[a] - lo[a] for a in other_axes(face.surface.axis))  # what is built on it is about as wide
    return 2.0 ** max(-MOST_DOUBLINGS, min(MOST_DOUBLINGS, round(math.log2(SIZE / longest))))


def standing_box(box: Cell, face: Halfspace, scale: float) -> Cell:
    """``box`` with its side opposite ``face`` moved so that, scaled by ``scale``, the box is a
    whole number of mm deep below the face (at least 1), and at most as deep as the face is long.

    The box stands for the part in a prompt; the part itself is what candidates are checked
    against. The model, shown a top face at a height such as 25.933336 (GEOUNED's decimals), writes
    cells from the foot of the box up beside it, as GEOUNED's cells continue one another; at 26 it
    builds on the face. Shown a pillar (the top of a pin standing up), it does the same.
    """
    assert isinstance(face.surface, AxisPlane)
    up, top = face.surface.axis, face.surface.offset
    lo, hi = bounding_box([box])
    longest = max(hi[a] - lo[a] for a in other_axes(up))
    depth = max(1, round(min(hi[up] - lo[up], longest) * scale)) / scale
    if face.sense < 0:  # the box below the face: the face is its high side
        lo[up] = top - depth
    else:
        hi[up] = top + depth
    return shapes.box(tuple(lo), tuple(hi))


def whole_sides(box: Cell, face: Halfspace, scale: float, keep: Sequence[Surface] = ()) -> Cell:
    """``box`` with the face's sides moved so that, scaled by ``scale``, the face is a whole number
    of mm long each way (at least 1): its high side moved, or its low one when the high is in ``keep``
    (surfaces to build on stay where they are; both kept, that way is left as it is).

    Shown a face 31.739988 mm long (GEOUNED's decimals), the model found no cell to build on it
    in a minute; shown 32, it did. The box shown this way stands for the box as it is, which the
    completion's names mean and its cells are checked against (see
    :func:`csgpt.complete.complete._in_frame`).
    """
    assert isinstance(face.surface, AxisPlane)
    lo, hi = bounding_box([box])
    planes = {(s.axis, s.offset) for s in keep if isinstance(s, AxisPlane)}
    for a in other_axes(face.surface.axis):
        length = max(1, round((hi[a] - lo[a]) * scale)) / scale
        if (a, hi[a]) not in planes:
            hi[a] = lo[a] + length
        elif (a, lo[a]) not in planes:
            lo[a] = hi[a] - length
    return shapes.box(tuple(lo), tuple(hi))
