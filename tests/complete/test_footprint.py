import pytest

from csgpt.complete.footprint import footprint
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.shapes import box
from csgpt.csg.surfaces import Plane, XPlane, YPlane, ZCylinder, ZPlane

PLATE = box((0.0, 0.0, 0.0), (40.0, 20.0, 10.0))  # a 40 x 20 x 10 mm box, built on at its top face
TOP = Halfspace(ZPlane(10.0), -1)


def test_a_block_on_the_top_face_stays_on_it_and_a_bar_past_its_end_overhangs_by_how_far_it_runs():
    face = footprint([PLATE], {TOP})
    assert face is not None
    on_it = box((0.0, 0.0, 10.0), (32.0, 20.0, 28.0))
    past_the_end = box((0.0, 0.0, 10.0), (50.0, 20.0, 30.0))
    assert face.overhang([on_it]) == 0.0 and face.holds([on_it])
    assert face.overhang([past_the_end]) == 10.0 and not face.holds([past_the_end])
    assert face.overhang([on_it, past_the_end]) == 10.0  # the furthest cell counts


def test_a_boss_on_the_face_stays_on_it():
    face = footprint([PLATE], {TOP})
    boss = Cell((Halfspace(ZCylinder(20.0, 10.0, 5.0), -1), Halfspace(ZPlane(10.0), 1), Halfspace(ZPlane(15.0), -1)))
    assert face is not None and face.holds([boss])


def test_the_footprint_is_the_faces_on_the_plane_not_the_whole_part():
    """A step: a low block (z 0..5, x 0..40) and a high one beside it (x 40..60, z 0..10). The low
    block's top is the face; a cell standing on it over the high block's x range reaches past it."""
    low, high = box((0.0, 0.0, 0.0), (40.0, 20.0, 5.0)), box((40.0, 0.0, 0.0), (60.0, 20.0, 10.0))
    face = footprint([low, high], {Halfspace(ZPlane(5.0), -1)})
    assert face is not None
    assert face.holds([box((10.0, 5.0, 5.0), (30.0, 15.0, 8.0))])
    assert face.overhang([box((30.0, 0.0, 10.0), (50.0, 20.0, 12.0))]) == 10.0


def test_no_footprint_without_one_face_of_an_axis_plane():
    assert footprint([PLATE], set()) is None
    assert footprint([PLATE], {TOP, Halfspace(XPlane(40.0), -1)}) is None  # two faces: no one outline
    assert footprint([PLATE], {Halfspace(ZPlane(30.0), -1)}) is None  # no cell has a face on that plane


def test_a_block_that_bridges_a_slot_in_the_face_reaches_past_it_by_how_far_it_gets_from_the_rims():
    """A plate with a slot: two walls (x 0..10 and 30..40) on a floor under the slot (z 0..5).
    The face at z = 10 is the walls' tops; a block across the slot's middle is 10 mm from either."""
    left, right = box((0.0, 0.0, 0.0), (10.0, 20.0, 10.0)), box((30.0, 0.0, 0.0), (40.0, 20.0, 10.0))
    floor = box((10.0, 0.0, 0.0), (30.0, 20.0, 5.0))
    face = footprint([left, floor, right], {TOP})
    assert face is not None
    assert face.holds([box((0.0, 0.0, 10.0), (10.0, 20.0, 15.0))])  # on one wall
    assert face.overhang([box((0.0, 0.0, 10.0), (40.0, 20.0, 15.0))]) == 10.0  # across the slot
    assert face.overhang([box((5.0, 5.0, 10.0), (15.0, 15.0, 15.0))]) == 5.0  # into it from one rim


def test_on_an_l_shaped_face_a_block_over_its_missing_corner_reaches_past_it():
    """Two cells make an L (x 0..20 by y 0..10, and x 0..10 by y 10..20); the corner x, y > 10 is off it."""
    a, b = box((0.0, 0.0, 0.0), (20.0, 10.0, 10.0)), box((0.0, 10.0, 0.0), (10.0, 20.0, 10.0))
    face = footprint([a, b], {TOP})
    assert face is not None
    assert face.holds([box((0.0, 0.0, 10.0), (20.0, 10.0, 12.0)), box((0.0, 0.0, 10.0), (10.0, 20.0, 12.0))])
    assert face.overhang([box((0.0, 0.0, 10.0), (20.0, 20.0, 12.0))]) == 10.0
    assert face.overhang([box((12.0, 12.0, 10.0), (14.0, 14.0, 12.0))]) == 4.0  # 4 mm from both arms


def test_a_bar_past_the_end_of_the_face_is_cut_back_to_its_edge_and_then_stays_on_it():
    face = footprint([PLATE], {TOP})
    assert face is not None
    past_the_end = box((0.0, 0.0, 10.0), (50.0, 20.0, 30.0))
    (cut,) = face.trim([past_the_end]) or ()
    assert cut == box((0.0, 0.0, 10.0), (40.0, 20.0, 30.0)) and face.holds([cut])
    assert face.fits([past_the_end]) and not face.holds([past_the_end])


def test_nothing_is_cut_from_cells_on_the_face_nor_from_a_boss_that_runs_past_its_edge():
    face = footprint([PLATE], {TOP})
    assert face is not None
    assert face.trim([box((0.0, 0.0, 10.0), (32.0, 20.0, 28.0))]) is None  # it stays: nothing to cut
    boss = Cell((Halfspace(ZCylinder(38.0, 10.0, 5.0), -1), Halfspace(ZPlane(10.0), 1), Halfspace(ZPlane(15.0), -1)))
    assert face.trim([boss]) is None and not face.fits([boss])  # sliced flat at the edge it would be no boss


def test_a_block_across_a_slot_is_not_made_to_fit_by_cutting_it_to_the_faces_outline():
    left, right = box((0.0, 0.0, 0.0), (10.0, 20.0, 10.0)), box((30.0, 0.0, 0.0), (40.0, 20.0, 10.0))
    face = footprint([left, box((10.0, 0.0, 0.0), (30.0, 20.0, 5.0)), right], {TOP})
    assert face is not None
    assert not face.fits([box((0.0, 0.0, 10.0), (50.0, 20.0, 15.0))])  # cut to x = 40, it still spans the slot


def test_a_wedge_that_a_tilted_plane_runs_past_the_end_is_cut_off_at_the_faces_edge():
    """A ramp on the box's top, x 0..50 at its foot (x + z <= 60, z 10..30): the edge x = 40 is added."""
    face = footprint([PLATE], {TOP})
    assert face is not None
    ramp = Cell(
        (
            Halfspace(XPlane(0.0), 1),
            Halfspace(YPlane(0.0), 1),
            Halfspace(YPlane(20.0), -1),
            Halfspace(ZPlane(10.0), 1),
            Halfspace(ZPlane(30.0), -1),
            Halfspace(Plane(1.0, 0.0, 1.0, 60.0), -1),
        )
    )
    assert face.overhang([ramp]) == pytest.approx(10.0)
    (cut,) = face.trim([ramp]) or ()
    assert cut.halfspaces == (*ramp.halfspaces, Halfspace(XPlane(40.0), -1)) and face.holds([cut])
