"""The places an instruction names, in which frame, and whether an answer edits there.

An instruction may say where: a point, ``remove the ring at (15, 5, 6)`` (a spot on the feature,
such as the centre of its box; two numbers, ``the boss at (25, 35)``, are x and y, as on a plate's
drawing), or some coordinates by name, ``make the hole at (x=18.5, y=73.0) 2 mm wider`` (a hole's
axis). A person writes them in the part's own frame; the edit model reads the
part moved so that its box starts at the origin, so :func:`in_prompt_frame` moves the instruction's
places with it.

The model chooses what to edit, and the geometry can confirm where: :func:`places_edited` counts
the named places an answer edits at, and the search ranks answers that edit at more of them first
(:mod:`csgpt.edit.edit`). A remove answer edits at a place when the box of a cell it removes or adds
holds it; a change answer, when a changed surface (before or after the change) passes through it.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from csgpt.csg.aligned import axis_box
from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import Surface, parameters
from csgpt.script.edits import EditAnswer
from csgpt.script.model import Script
from csgpt.script.writer import format_number

__all__ = ["Place", "in_prompt_frame", "named_places", "names_at", "places_edited", "position_axis", "without_places"]

AXES = "xyz"
TOLERANCE = 0.1
"""How far (mm) a place may be from what it names: instructions round coordinates to 0.1 mm."""

_NUMBER = r"-?\d+(?:\.\d+)?"
_POINT = re.compile(rf"\(\s*({_NUMBER})\s*,\s*({_NUMBER})\s*(?:,\s*({_NUMBER})\s*)?\)", re.ASCII)
_NAMED = re.compile(rf"\(\s*[xyz]\s*=\s*{_NUMBER}(?:\s*,\s*[xyz]\s*=\s*{_NUMBER}){{0,2}}\s*\)", re.ASCII)
_COORDINATE = re.compile(rf"([xyz])\s*=\s*({_NUMBER})", re.ASCII)


@dataclass(frozen=True)
class Place:
    """A place an instruction names: a value for each axis it gives (0, 1, 2 for x, y, z)."""

    at: tuple[tuple[int, float], ...]

    def moved(self, shift: Sequence[float]) -> Place:
        return Place(tuple((axis, value + shift[axis]) for axis, value in self.at))


def _places(instruction: str) -> list[tuple[re.Match[str], Place]]:
    found = [
        (m, Place(tuple((axis, float(v)) for axis, v in enumerate(m.groups()) if v is not None)))
        for m in _POINT.finditer(instruction)
    ]
    for m in _NAMED.finditer(instruction):
        found.append((m, Place(tuple((AXES.index(a), float(v)) for a, v in _COORDINATE.findall(m.group(0))))))
    return sorted(found, key=lambda f: f[0].start())


def named_places(instruction: str) -> tuple[Place, ...]:
    """The places the instruction names, in the order it names them."""
    return tuple(place for _, place in _places(instruction))


def _written(match: re.Match[str], place: Place) -> str:
    if match.re is _POINT:
        return "(" + ", ".join(format_number(value) for _, value in place.at) + ")"
    return "(" + ", ".join(f"{AXES[axis]}={format_number(value)}" for axis, value in place.at) + ")"


def without_places(instruction: str) -> str:
    """The instruction with each place it names left out (its coordinates are no sizes)."""
    out, end = [], 0
    for match, _ in _places(instruction):
        out.append(instruction[end : match.start()])
        end = match.end()
    return "".join([*out, instruction[end:]])


def in_prompt_frame(instruction: str, shift: Sequence[float]) -> str:
    """The instruction with its places moved by ``shift`` (what moves the part into the prompt's frame);
    unchanged when the shift is none."""
    if not any(shift):
        return instruction
    out, end = [], 0
    for match, place in _places(instruction):
        out += [instruction[end : match.start()], _written(match, place.moved(shift))]
        end = match.end()
    return "".join([*out, instruction[end:]])


def _in_box(cell: Cell, place: Place) -> bool:
    box = axis_box(cell)
    return all(box[axis][0] - TOLERANCE <= value <= box[axis][1] + TOLERANCE for axis, value in place.at)


def position_axis(key: str) -> int | None:
    """The axis a surface's number places it on (``x0``, ``y0``, ``z0``), or None (a radius, a tilted plane's)."""
    return AXES.index(key[0]) if key in ("x0", "y0", "z0") else None


def _through(surface: Surface, place: Place) -> bool:
    """Whether the surface passes through the place: a cylinder whose axis meets it (on the coordinates it
    names across the axis), or a plane at a place of one coordinate, its own."""
    values = parameters(surface)
    named = dict(place.at)
    if "r" in values:  # an axis-aligned cylinder: its axis's two coordinates across (x0, y0 of a ZCylinder)
        given = [(position_axis(key), v) for key, v in values.items() if position_axis(key) in named]
        return bool(given) and all(abs(named[axis] - v) <= TOLERANCE for axis, v in given if axis is not None)
    if len(values) == 1 and len(named) == 1:  # an axis-aligned plane (x0=...), at a place of that one coordinate
        ((key, v),) = values.items()
        axis = position_axis(key)
        return axis in named and abs(named[axis] - v) <= TOLERANCE
    return False  # a plane at one of a hole's two coordinates (x=18.5 of (x=18.5, y=73.0)) names no hole


def places_edited(answer: EditAnswer, before: Script, places: Sequence[Place]) -> int:
    """How many of the places the answer edits at (see the module's text)."""
    if answer.changed:
        surfaces = [before.names[n] for n in answer.changed] + [answer.added.names[n] for n in answer.changed]
        return sum(any(_through(s, place) for s in surfaces) for place in places)
    touched = [before.cells[i] for i in answer.removed] + list(answer.added.cells)
    return sum(any(_in_box(c, place) for c in touched) for place in places)


def names_at(part: Script, places: Sequence[Place]) -> tuple[list[str], list[str]]:
    """The names of the part's cells whose box holds one of the places, and of its surfaces that pass
    through one, in order."""
    cells = [f"C{i + 1}" for i, c in enumerate(part.cells) if any(_in_box(c, p) for p in places)]
    surfaces = [
        n for n in sorted(part.names, key=lambda n: int(n[1:])) if any(_through(part.names[n], p) for p in places)
    ]
    return cells, surfaces
