import numpy as np

from csgpt.csg import Cell, Halfspace, Part, XPlane, ZCylinder, coincide
from csgpt.csg.shapes import box


def test_membership_follows_openmc_senses():
    cell = Cell((Halfspace(XPlane(0), 1), Halfspace(ZCylinder(0, 0, 5), -1)))
    assert (1, 0, 100) in cell
    assert (-1, 0, 0) not in cell
    assert (1, 6, 0) not in cell
    assert (0, 0, 0) not in cell  # on the plane: membership is strict


def test_part_cell_index_takes_the_first_cell():
    part = Part((box((0, 0, 0), (10, 10, 10)), box((5, 0, 0), (20, 10, 10))))
    index = part.cell_index(np.array([[1, 1, 1], [7, 1, 1], [15, 1, 1], [30, 1, 1]]))
    assert index.tolist() == [0, 0, 1, -1]


def test_canonical_order_and_intersection():
    a = box((0, 0, 0), (1, 1, 1))
    shuffled = Cell(tuple(reversed(a.halfspaces)) + a.halfspaces[:1])
    assert shuffled.canonical() == a.canonical()
    assert (a & a) == a


def test_equality_is_exact_and_coincidence_is_tolerant():
    assert XPlane(1.0) != XPlane(1.0 + 1e-9)
    assert hash(XPlane(1.0)) == hash(XPlane(1.0))
    assert coincide(XPlane(1.0), XPlane(1.0 + 1e-9))
    assert not coincide(XPlane(1.0), XPlane(1.1))
