"""The reuse rules: which surfaces a completion builds on, and when it has used them all.

A completion must use every surface of its input's reuse line (or of the names a user gives in
its place): some cell of the completion has a half-space on it. Surfaces are named as the input
script names them; each named surface counts once.

A completion built *on* those faces, as a designer who picks a face means it, also stays off the
input's side of each (:func:`input_sides`): the side every input cell bounded by the surface
lies on (the top face of a plate, the outside of a shaft), or, for an axis plane with input
cells on both sides, the side whose faces on it are the part's outside (a plate's top with studs
standing on it). A cell takes that side only as a bound, standing beyond another of the faces (a
stud on the plate up to the other studs' top, :func:`off_side`). GEOUNED's training pairs do not
keep to this: their completions often share a surface sideways, the two cells side by side under
one plane.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from csgpt.csg import tolerances
from csgpt.csg.aligned import align
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.contact import contact_area
from csgpt.csg.surfaces import Surface, XPlane, YPlane, ZPlane
from csgpt.csg.volume import slice_area
from csgpt.errors import CsgptError
from csgpt.script.model import Script

__all__ = ["input_sides", "named_surfaces", "off_side", "undefined_names", "unused_surfaces"]


def unused_surfaces(cells: Iterable[Cell], reuse: Sequence[Surface]) -> list[Surface]:
    """The surfaces of ``reuse`` that no cell of ``cells`` uses, in ``reuse``'s order."""
    used = {s for c in cells for s in c.surfaces}
    return [s for s in reuse if s not in used]


def input_sides(cells: Iterable[Cell], reuse: Sequence[Surface]) -> frozenset[Halfspace]:
    """The half-space of each reuse surface that holds the input, where the input is on one side of it.

    That is the side every cell of ``cells`` bounded by the surface takes. An axis plane the input
    bounds from both sides has the side of the part's outside face on it (:func:`_outside_side`)
    when there is one; a surface the input bounds from both sides otherwise, or not at all, has none.
    """
    cells = tuple(cells)
    sides: dict[Surface, set[Halfspace]] = {s: set() for s in reuse}
    for cell in cells:
        for h in cell.halfspaces:
            if h.surface in sides:
                sides[h.surface].add(h)
    found = set()
    for surface, hs in sides.items():
        if len(hs) == 1:
            found.add(next(iter(hs)))
        elif len(hs) == 2 and isinstance(surface, XPlane | YPlane | ZPlane) and (side := _outside_side(cells, surface)):
            found.add(side)
    return frozenset(found)


def _outside_side(cells: Sequence[Cell], plane: XPlane | YPlane | ZPlane) -> Halfspace | None:
    """The side of a plane with input cells on both sides whose cells' faces on it are, in part,
    the outside of the part, while those of the cells on the other side all lie against them
    (studs standing on a plate's top face: the plate's side); None when both sides show outside
    faces, or neither does, or the cells cannot be read exactly (a general cylinder).

    Judged by areas: a side's faces on the plane less the patches where cells of the two sides meet.
    """
    below = [c for c in cells if Halfspace(plane, -1) in c.halfspaces]
    above = [c for c in cells if Halfspace(plane, 1) in c.halfspaces]

    def face(cell: Cell) -> float:
        return slice_area(
            align(Cell(tuple(h for h in cell.halfspaces if h.surface != plane))), plane.axis, plane.offset
        )

    try:
        met = sum(contact_area(a, b) for a in below for b in above)
        outside_below = sum(map(face, below)) - met
        outside_above = sum(map(face, above)) - met
    except CsgptError:
        return None
    least = max(tolerances.AREA, 1e-6 * met)
    if outside_below > least >= outside_above:
        return Halfspace(plane, -1)
    if outside_above > least >= outside_below:
        return Halfspace(plane, 1)
    return None


def off_side(cells: Iterable[Cell], closed: Iterable[Halfspace]) -> list[tuple[int, Halfspace]]:
    """The cells (by index) that take one of the ``closed`` half-spaces (see :func:`input_sides`), with it,
    without standing beyond another closed face: taking the other side of its surface.

    A stud on a plate, built on the plate's top and up to the other studs' top, takes the input's
    side of the studs' top face as its bound; beside the part, under the one face, a cell takes it alone.
    """
    shut = frozenset(closed)
    found: list[tuple[int, Halfspace]] = []
    for i, cell in enumerate(cells):
        taken = set(cell.halfspaces)
        if any(-h in taken for h in shut):
            continue
        found.extend((i, h) for h in cell.halfspaces if h in shut)
    return found


def undefined_names(script: Script, names: Iterable[str]) -> list[str]:
    """The names that are none of the script's surfaces, in their order."""
    return [n for n in names if n not in script.names]


def named_surfaces(script: Script, names: Iterable[str]) -> tuple[Surface, ...]:
    """The script's surfaces that ``names`` name, each once, in the order first named.

    Raises:
        KeyError: a name is none of the script's surfaces (see :func:`undefined_names`).
    """
    return tuple(dict.fromkeys(script.names[n] for n in names))
