"""The model's frame: a box turned so that the face to build on is its top, scaled, and mapped back exactly."""

import pytest

from csgpt.complete.frame import face_frame
from csgpt.csg.aligned import bounding_box
from csgpt.csg.cells import Halfspace
from csgpt.csg.shapes import box
from csgpt.script import read_script, write_script

# A real part's numbers: six decimals, not at the origin in x (ABC 00001011's top strip).
LOWER = box((21.964291, 0.0, 0.0), (66.935709, 6.35, 25.4))
UPPER = box((21.964291, 0.0, 25.4), (40.0, 6.35, 35.17966))
ENVELOPE = box((21.964291, 0.0, 0.0), (66.935709, 6.35, 35.17966))


@pytest.mark.parametrize("side", range(6))
def test_each_face_of_the_box_becomes_its_top_and_the_part_maps_back_exactly(side):
    face = ENVELOPE.halfspaces[side]  # the box's side of one of its six planes
    frame = face_frame(ENVELOPE, face, (LOWER, UPPER))
    (turned,) = frame.into([ENVELOPE])
    lo, hi = bounding_box([turned])
    assert lo == [0.0, 0.0, 0.0] and 28 <= max(hi) <= 57  # at the origin, about 40 mm across
    top = [h for h in turned.halfspaces if h.surface.axis == 2 and h.sense < 0]
    assert top == [Halfspace(top[0].surface, -1)] and top[0].surface.offset == hi[2]
    images = dict(zip(ENVELOPE.halfspaces, turned.halfspaces))
    assert images[face] == top[0]  # the face is the top: the box below it
    assert frame.back(frame.inside) == (LOWER, UPPER)  # every half-space of the part to itself, bit for bit
    assert read_script(write_script([turned])).cells == (turned,)  # the prompt reads back as the frame's box


@pytest.mark.parametrize("side", range(6))
def test_a_cell_on_top_in_the_frame_is_beyond_the_face_where_the_part_is(side):
    face = ENVELOPE.halfspaces[side]
    frame = face_frame(ENVELOPE, face, (LOWER, UPPER))
    (turned,) = frame.into([ENVELOPE])
    _, hi = bounding_box([turned])
    (on_top,) = frame.back([box((0.0, 0.0, hi[2]), (hi[0] / 2, hi[1] / 2, hi[2] + 8.0))])
    (b_lo, b_hi), (e_lo, e_hi) = bounding_box([on_top]), bounding_box([ENVELOPE])
    axis, offset = face.surface.axis, face.surface.offset
    if face.sense < 0:  # a high face: the cell above it
        assert b_lo[axis] == pytest.approx(offset) and b_hi[axis] > e_hi[axis]
    else:
        assert b_hi[axis] == pytest.approx(offset) and b_lo[axis] < e_lo[axis]
    assert any(h.surface == face.surface and h.sense == -face.sense for h in on_top.halfspaces)  # the face itself


def test_a_small_part_is_scaled_up_and_a_large_one_down_by_powers_of_two():
    small, large = box((0, 0, 0), (10, 10, 10)), box((0, 0, 0), (300, 100, 20))
    assert face_frame(small, small.halfspaces[5], [small]).scale == 4.0
    assert face_frame(large, large.halfspaces[5], [large]).scale == 0.125


def test_a_turned_cell_is_written_with_its_planes_in_x_y_z_order_lowest_first():
    from csgpt.complete.frame import in_axis_order

    face = ENVELOPE.halfspaces[0]  # the -x side: x becomes z, flipped
    frame = face_frame(ENVELOPE, face, [ENVELOPE], scale=1.0)
    (turned,) = frame.inside
    ordered = in_axis_order(turned)
    assert set(ordered.halfspaces) == set(turned.halfspaces)
    planes = [(h.surface.axis, h.surface.offset) for h in ordered.halfspaces]
    assert planes == sorted(planes) and [a for a, _ in planes] == [0, 0, 1, 1, 2, 2]


@pytest.mark.parametrize("side", range(6))
def test_the_box_shown_for_the_part_is_a_whole_number_of_mm_deep_below_the_face_in_the_frame(side):
    """ENVELOPE's top (z = 35.17966, 45 x 6.35 mm) in the frame is at 35.17966 before: GEOUNED's decimals."""
    from csgpt.complete.frame import face_scale, standing_box

    face = ENVELOPE.halfspaces[side]
    scale = face_scale(ENVELOPE, face)
    shown = standing_box(ENVELOPE, face, scale)
    assert face in shown.halfspaces  # the face stays a side of the box, the part's own plane
    (turned,) = face_frame(shown, face, (LOWER, UPPER), scale).into([shown])
    lo, hi = bounding_box([turned])
    assert lo == [0.0, 0.0, 0.0] and hi[2] == round(hi[2]) >= 1
    e_lo, e_hi = bounding_box([ENVELOPE])
    axis = face.surface.axis
    longest = max(e_hi[a] - e_lo[a] for a in range(3) if a != axis)
    assert hi[2] <= round(min(e_hi[axis] - e_lo[axis], longest) * scale) + 1e-9  # no deeper than the face is long


def test_a_pillar_is_shown_as_a_block_no_deeper_than_its_top_face_is_long():
    """The top of a pin 0.6 x 0.6 mm, 8 mm high: scaled by 32 (the most), 19.2 mm square, shown 19 deep, not 256."""
    from csgpt.complete.frame import face_scale, standing_box

    pin = box((0.2, 0.2, -3.0), (0.8, 0.8, 5.0))
    top = pin.halfspaces[5]
    scale = face_scale(pin, top)
    assert scale == 32.0
    shown = standing_box(pin, top, scale)
    frame = face_frame(shown, top, [pin], scale)
    (in_frame,) = frame.into([shown])
    assert bounding_box([in_frame])[1][2] == 19.0
    assert bounding_box(frame.inside)[0][2] < 0  # the pin itself, which candidates are checked against, reaches below


@pytest.mark.parametrize("side", range(6))
def test_the_box_shown_for_the_part_is_a_whole_number_of_mm_across_the_face_in_the_frame(side):
    """ENVELOPE's top is 44.971418 x 6.35 mm: shown 45 x 6 (scaled by 1), its planes to build on where they are."""
    from csgpt.complete.frame import face_scale, standing_box, whole_sides

    face = ENVELOPE.halfspaces[side]
    scale = face_scale(ENVELOPE, face)
    stood = standing_box(ENVELOPE, face, scale)
    shown = whole_sides(stood, face, scale)
    assert face in shown.halfspaces
    (turned,) = face_frame(shown, face, (LOWER, UPPER), scale).into([shown])
    lo, hi = bounding_box([turned])
    assert lo == [0.0, 0.0, 0.0] and all(v == round(v) >= 1 for v in hi)
    kept = [h.surface for h in stood.halfspaces if h.surface.axis != face.surface.axis]
    assert set(whole_sides(stood, face, scale, keep=kept).halfspaces) == set(stood.halfspaces)  # nothing to move


def test_a_side_to_build_on_stays_and_the_side_across_from_it_moves():
    from csgpt.complete.frame import whole_sides

    block = box((0.0, 0.0, 0.0), (31.739988, 12.304512, 17.933336))
    top, plus_x = block.halfspaces[5], block.halfspaces[1]
    assert bounding_box([whole_sides(block, top, 1.0)]) == ([0.0, 0.0, 0.0], [32.0, 12.0, 17.933336])
    lo, hi = bounding_box([whole_sides(block, top, 1.0, keep=[plus_x.surface])])
    assert hi[0] == 31.739988 and lo[0] == pytest.approx(31.739988 - 32.0)
