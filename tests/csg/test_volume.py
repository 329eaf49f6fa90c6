import math

import numpy as np
import pytest

from csgpt.csg import (
    Cell,
    Halfspace,
    XCylinder,
    XPlane,
    YCylinder,
    YPlane,
    ZCylinder,
    ZPlane,
    cell_volume,
    is_bounded,
    is_empty,
    overlap_volume,
)
from csgpt.csg.shapes import box, capped_cylinder, cylinder
from csgpt.csg.surfaces import Cylinder, Plane
from csgpt.errors import GeometryError, UnsupportedSurfaceError


def test_box_and_holed_box():
    assert cell_volume(box((0, 0, 0), (40, 20, 10))) == 8000
    holed = box((0, 0, 0), (40, 20, 10), holes=[cylinder(2, (20, 10), 6)])
    assert cell_volume(holed) == pytest.approx(8000 - 360 * math.pi, rel=1e-12)


def test_crossing_cylinders_have_the_steinmetz_volumes():
    x = capped_cylinder(0, (0, 0), 5, -10, 10)
    y = capped_cylinder(1, (0, 0), 5, -10, 10)
    z = capped_cylinder(2, (0, 0), 5, -10, 10)
    assert overlap_volume(x, y) == pytest.approx(16 / 3 * 125, rel=1e-9)
    assert cell_volume(x & y & z) == pytest.approx(8 * (2 - math.sqrt(2)) * 125, rel=1e-9)


def test_mixed_axes_match_monte_carlo():
    cell = box((-8, -6, -7), (8, 6, 7), holes=[cylinder(0, (1, 2), 4), cylinder(1, (2, 0), 3)])
    cell = Cell(cell.halfspaces + (Halfspace(ZCylinder(1, -1, 5), -1),))
    points = np.random.default_rng(1).uniform([-8, -6, -7], [8, 6, 7], (1_000_000, 3))
    share = cell.contains(points).mean()
    box_volume = 16 * 12 * 14
    assert cell_volume(cell) == pytest.approx(share * box_volume, abs=4 * box_volume * math.sqrt(share / 1e6))


def test_boundedness_and_emptiness():
    inside_cylinder = Cell((Halfspace(ZCylinder(0, 0, 5), -1),))
    assert not is_bounded(inside_cylinder)
    assert cell_volume(inside_cylinder) == math.inf
    assert is_bounded(capped_cylinder(2, (0, 0), 5, 0, 1))
    half_space = Cell((Halfspace(XPlane(0), 1),))
    assert not is_bounded(half_space)
    contradiction = Cell((Halfspace(XPlane(0), 1), Halfspace(XPlane(-1), -1)))
    assert is_bounded(contradiction) and is_empty(contradiction)
    # Unbounded along z, but the hole swallows the whole cross-section: no volume at all.
    swallowed = Cell(box((0, 0, 0), (1, 1, 1)).halfspaces[:4] + (Halfspace(ZCylinder(0.5, 0.5, 5), 1),))
    assert is_bounded(swallowed) and is_empty(swallowed)
    # Outside an x-cylinder and above a plane: unbounded.
    assert not is_bounded(Cell((Halfspace(XCylinder(0, 0, 1), 1), Halfspace(ZPlane(0), 1))))
    assert is_bounded(Cell((Halfspace(YCylinder(0, 0, 1), -1), Halfspace(YPlane(0), 1), Halfspace(YPlane(3), -1))))


def test_general_cylinders_are_reported_unsupported():
    with pytest.raises(UnsupportedSurfaceError, match="unsupported surface Cylinder"):
        cell_volume(Cell((Halfspace(Cylinder(0, 0, 0, 1, 1, 1, 0), -1),)))


def test_a_plane_without_a_normal_is_an_error():
    with pytest.raises(GeometryError, match="no direction"):
        cell_volume(Cell((Halfspace(Plane(0, 0, 0, 1), -1), Halfspace(XPlane(0), 1))))
