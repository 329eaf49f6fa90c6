from csgpt.complete.footprint import footprint
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.shapes import box
from csgpt.csg.surfaces import XPlane, ZCylinder, ZPlane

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
