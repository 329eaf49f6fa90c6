"""Families of mechanical parts: round-millimetre parameters, their checks, and the solids they make.

A family is three small functions. ``draw`` picks proportions, positions and counts from a seeded
numpy ``Generator`` as a designer would: lengths on a 5 or 10 mm grid, thicknesses and drill
sizes from preferred values, hole centres on whole millimetres. ``problems`` says why a
combination cannot be made (a hole wider than its plate, studs that do not fit, a wall under
:data:`MIN_WALL`); the empty list means it can. ``recipe`` lists the axis-aligned boxes and
axis-parallel cylinders to add and cut, in order; :mod:`csgpt.synth.generate` turns a recipe into
a solid with the CAD kernel. This package needs numpy only.

Every recipe keeps cylinders whole: a hole or boss lies inside the face it meets with a wall
left around it, so each cylindrical face is a full circle and no face is tangent to another.

The modules: :mod:`~csgpt.synth.families.base` (primitives, draws and checks that every family
uses), one per group of families (:mod:`~csgpt.synth.families.plates`,
:mod:`~csgpt.synth.families.turned`, :mod:`~csgpt.synth.families.brackets`,
:mod:`~csgpt.synth.families.blocks`), and :mod:`~csgpt.synth.families.registry`, which holds
:data:`FAMILIES`.
"""

from csgpt.synth.families.base import (
    MIN_WALL,
    Box,
    Checks,
    Cylinder,
    Draw,
    ImpossiblePart,
    Params,
    Recipe,
    Step,
    add,
    box,
    cut,
    xcyl,
    ycyl,
    zcyl,
)
from csgpt.synth.families.registry import FAMILIES, Family, check

__all__ = [
    "FAMILIES",
    "MIN_WALL",
    "Box",
    "Checks",
    "Cylinder",
    "Draw",
    "Family",
    "ImpossiblePart",
    "Params",
    "Recipe",
    "Step",
    "add",
    "box",
    "check",
    "cut",
    "xcyl",
    "ycyl",
    "zcyl",
]
