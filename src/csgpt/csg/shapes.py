"""Shorthands for the cells parts are usually made of: boxes and capped cylinders."""

from __future__ import annotations

from collections.abc import Sequence

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import XCylinder, YCylinder, ZCylinder, axis_plane

__all__ = ["box", "cylinder", "capped_cylinder"]

_CYLINDERS = (XCylinder, YCylinder, ZCylinder)
Vector = Sequence[float]
AnyCylinder = XCylinder | YCylinder | ZCylinder


def box(lo: Vector, hi: Vector, *, holes: Sequence[AnyCylinder] = ()) -> Cell:
    """The box ``lo <= p <= hi``, minus the insides of the given cylinders."""
    halfspaces = []
    for axis in range(3):
        halfspaces += [Halfspace(axis_plane(axis, lo[axis]), 1), Halfspace(axis_plane(axis, hi[axis]), -1)]
    halfspaces += [Halfspace(h, 1) for h in holes]
    return Cell(tuple(halfspaces))


def cylinder(axis: int, centre: tuple[float, float], r: float) -> AnyCylinder:
    """The cylinder along ``axis`` (0, 1, 2 for x, y, z) through ``centre`` on the other two axes."""
    cls: type[AnyCylinder] = _CYLINDERS[axis]
    return cls(centre[0], centre[1], r)


def capped_cylinder(
    axis: int, centre: tuple[float, float], r: float, lo: float, hi: float, *, bore: float | None = None
) -> Cell:
    """A solid cylinder between two planes across its axis, optionally with a coaxial bore."""
    halfspaces = [
        Halfspace(cylinder(axis, centre, r), -1),
        Halfspace(axis_plane(axis, lo), 1),
        Halfspace(axis_plane(axis, hi), -1),
    ]
    if bore is not None:
        halfspaces.append(Halfspace(cylinder(axis, centre, bore), 1))
    return Cell(tuple(halfspaces))
