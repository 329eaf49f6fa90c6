"""Moving, scaling, permuting and mirroring cells: the symmetries the dataset treats as equal.

An axis symmetry maps coordinate ``axis`` of a point to coordinate ``perm[axis]`` of its image,
multiplied by ``signs[axis]``; the 48 of them are every rotation and reflection of the cube.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import (
    AxisCylinder,
    AxisPlane,
    Cylinder,
    Plane,
    Surface,
    XCylinder,
    YCylinder,
    ZCylinder,
    axis_plane,
    other_axes,
)

__all__ = ["AXIS_SYMMETRIES", "Symmetry", "map_cells", "scale_cells", "translate_cells"]

Symmetry = tuple[tuple[int, int, int], tuple[int, int, int]]
"""``(perm, signs)``: a point's coordinate ``i`` becomes the image's coordinate ``perm[i]``, times ``signs[i]``."""

AXIS_SYMMETRIES: tuple[Symmetry, ...] = tuple(
    (perm, signs)  # type: ignore[misc]
    for perm in itertools.permutations(range(3))
    for signs in itertools.product((1, -1), repeat=3)
)

_CYLINDERS = (XCylinder, YCylinder, ZCylinder)
Vector = Sequence[float]


def _map_surface(s: Surface, perm: Vector, signs: Vector, shift: Vector, scale: float) -> tuple[Surface, int]:
    """The image of a surface under ``p -> scale * M p + shift``, and whether ``+S`` flips to ``-S``."""

    def coordinate(axis: int, value: float) -> float:
        return scale * signs[axis] * value + shift[int(perm[axis])]

    if isinstance(s, AxisPlane):
        return axis_plane(int(perm[s.axis]), coordinate(s.axis, s.offset)), int(signs[s.axis])
    if isinstance(s, AxisCylinder):
        centre = [0.0, 0.0, 0.0]
        for axis, value in zip(other_axes(s.axis), s.center):
            centre[int(perm[axis])] = coordinate(axis, value)
        new_axis = int(perm[s.axis])
        u, v = other_axes(new_axis)
        return _CYLINDERS[new_axis](centre[u], centre[v], scale * s.r), 1
    if isinstance(s, Plane):
        normal = [0.0, 0.0, 0.0]
        for axis, n in enumerate((s.a, s.b, s.c)):
            normal[int(perm[axis])] = signs[axis] * n
        d = scale * s.d + sum(n * t for n, t in zip(normal, shift))
        return Plane(normal[0], normal[1], normal[2], d), 1
    assert isinstance(s, Cylinder)
    point, direction = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    for axis, (p, d) in enumerate(zip((s.x0, s.y0, s.z0), (s.dx, s.dy, s.dz))):
        point[int(perm[axis])] = coordinate(axis, p)
        direction[int(perm[axis])] = signs[axis] * d
    x0, y0, z0 = point
    dx, dy, dz = direction
    return Cylinder(x0, y0, z0, scale * s.r, dx, dy, dz), 1


def map_cells(
    cells: Sequence[Cell],
    symmetry: Symmetry = ((0, 1, 2), (1, 1, 1)),
    shift: Vector = (0.0, 0.0, 0.0),
    scale: float = 1.0,
) -> tuple[Cell, ...]:
    """The cells under ``p -> scale * symmetry(p) + shift`` (scale must be positive)."""
    perm, signs = symmetry
    cache: dict[Surface, tuple[Surface, int]] = {}
    out = []
    for cell in cells:
        halfspaces = []
        for h in cell.halfspaces:
            if h.surface not in cache:
                cache[h.surface] = _map_surface(h.surface, perm, signs, shift, scale)
            image, flip = cache[h.surface]
            halfspaces.append(Halfspace(image, h.sense * flip))  # type: ignore[arg-type]
        out.append(Cell(tuple(halfspaces)))
    return tuple(out)


def translate_cells(cells: Sequence[Cell], shift: Vector) -> tuple[Cell, ...]:
    return map_cells(cells, shift=shift)


def scale_cells(cells: Sequence[Cell], factor: float) -> tuple[Cell, ...]:
    return map_cells(cells, scale=factor)
