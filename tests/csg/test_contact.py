import math

import numpy as np
import pytest

from csgpt.csg import Cell, Halfspace, XCylinder, ZCylinder, adjacent, contact_area, touching
from csgpt.csg.shapes import box, capped_cylinder, cylinder


def test_faces_edges_and_corners():
    a = box((0, 0, 0), (40, 20, 10))
    assert contact_area(a, box((40, 5, 0), (60, 30, 5))) == 75
    assert not adjacent(a, box((40, 20, 0), (60, 30, 5)))  # an edge
    assert not adjacent(a, box((40, 20, 10), (60, 30, 15)))  # a corner
    assert not touching(a, box((41, 0, 0), (60, 20, 10)))  # a gap


def test_a_plug_touches_its_hole_on_the_cylinder_side():
    plate = box((0, 0, 0), (40, 20, 10), holes=[cylinder(2, (20, 10), 6)])
    plug = capped_cylinder(2, (20, 10), 6, 0, 10)
    assert contact_area(plate, plug) == pytest.approx(2 * math.pi * 6 * 10, rel=1e-12)
    assert contact_area(plug, plate) == contact_area(plate, plug)


def test_a_boss_touches_the_top_face():
    plate = box((0, 0, 0), (40, 20, 10))
    boss = capped_cylinder(2, (20, 10), 6, 10, 25)
    assert contact_area(plate, boss) == pytest.approx(36 * math.pi, rel=1e-12)
    half_off = capped_cylinder(2, (40, 10), 6, 10, 25)  # centred on the plate's edge
    assert contact_area(plate, half_off) == pytest.approx(18 * math.pi, rel=1e-12)


def test_tangent_cylinders_touch_only_along_a_line():
    a = capped_cylinder(2, (0, 0), 5, 0, 10)
    b = capped_cylinder(2, (10, 0), 5, 0, 10)
    assert contact_area(a, b) == 0
    assert not touching(a, b)
    assert not touching(box((5, -5, 0), (9, 5, 10)), a)  # a box face tangent to the side


def test_cylinder_side_contact_cut_by_a_crossing_hole():
    block = box((-10, -10, -10), (10, 10, 10), holes=[cylinder(0, (0, 0), 4)])
    plug = Cell(
        (
            Halfspace(XCylinder(0, 0, 4), -1),
            *box((-10, -10, -10), (10, 10, 10)).halfspaces[:2],
            Halfspace(ZCylinder(0, 0, 3), 1),
        )
    )
    theta = np.linspace(0, 2 * np.pi, 400_001)[:-1]
    cut = np.clip(9 - (4 * np.cos(theta)) ** 2, 0, None)  # the crossing hole removes |x| < sqrt(cut)
    expected = 4 * 2 * np.pi * (20 - (2 * np.sqrt(cut)).mean())
    assert contact_area(block, plug) == pytest.approx(expected, rel=1e-6)
