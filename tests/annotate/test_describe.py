"""The offline notes: what they say of the example parts, and that what they say is true.

The property tests build parts whose features are known by construction (holes, bosses, shafts,
tiles, placements) and check each statement against the construction, or against the cells
directly (points beyond a hole's ends, bounding boxes, volumes).
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from csgpt.annotate.describe import CUBE, DISC, LONG, ROD, THIN, describe, describe_cells
from csgpt.csg import Part, cell_volume, check_part
from csgpt.csg.aligned import align
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.shapes import box, capped_cylinder, cylinder
from csgpt.csg.surfaces import Cylinder, Plane, YPlane, ZPlane
from csgpt.errors import CsgptError, GeometryError, UnsupportedSurfaceError
from csgpt.examples import EXAMPLES

SETTINGS = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.parametrize(
    ("name", "cut", "text"),
    [
        ("boss_plate", 1, "cylindrical boss on top"),
        ("boss_plate", 0, "plate and cylindrical boss on top"),
        ("bracket", 1, "upright plate with a through hole on top"),
        ("flange", 1, "hollow boss on top"),
        ("flange", 0, "hollow stepped disc, 2 diameters, 4 through holes"),
        ("stepped_shaft", 0, "stepped shaft, 3 diameters"),
        ("stepped_shaft", 1, "stepped shaft, 2 diameters, on the side"),
        ("manifold", 1, "ring on the side and cylindrical boss with a blind hole on top"),
        ("manifold", 0, "cube with 3 through holes, ring on the side and cylindrical boss with a blind hole on top"),
        ("pillar_block", 4, "4 pins and 2 upright plates (1 with a through hole), all on top"),
        (
            "pillar_block",
            0,
            "plate with a through hole, 4 pins on top and 2 upright plates (1 with a through hole) on top",
        ),
        ("chamfered_block", 1, "wedge on top"),
        ("chamfered_block", 0, "plate with a through hole and 3 chamfers and wedge on top"),
    ],
)
def test_notes_on_the_examples(name, cut, text):
    cells = EXAMPLES[name]().cells
    assert describe(cells[:cut], cells[cut:]) == text


def test_the_papers_examples():
    base = EXAMPLES["bracket"]().cells[0]
    assert describe((), (base,)) == "plate with 2 through holes"
    plate, boss = EXAMPLES["boss_plate"]().cells
    assert describe((plate,), (boss,)) == "cylindrical boss on top"
    shaft = EXAMPLES["stepped_shaft"]().cells
    assert describe((), shaft) == "stepped shaft, 3 diameters"


def open_end(cells, circle, at, beyond):
    """Whether the points of a hole's disc just beyond ``at`` lie outside every cell (sampled)."""
    u, v = (a for a in range(3) if a != circle.axis)
    rho = np.linspace(0.0, 0.95, 5)[:, None] * circle.r
    phi = np.linspace(0.0, 2.0 * math.pi, 16, endpoint=False)[None, :]
    points = np.zeros((rho.size * phi.size, 3))
    points[:, u] = (circle.cu + rho * np.cos(phi)).ravel()
    points[:, v] = (circle.cv + rho * np.sin(phi)).ravel()
    points[:, circle.axis] = at + beyond
    return not Part(tuple(cells)).contains(points).any()


@st.composite
def drilled_plates(draw):
    """A plate with 0..4 holes along z that do not meet, and maybe a block under part of it."""
    w, d = draw(st.integers(30, 90)), draw(st.integers(30, 90))
    h = draw(st.integers(3, 12))
    holes = []
    for _ in range(draw(st.integers(0, 4))):
        r = draw(st.integers(1, 4))
        x, y = draw(st.integers(r + 1, w - r - 1)), draw(st.integers(r + 1, d - r - 1))
        if all(math.hypot(x - a, y - b) > r + s + 0.5 for a, b, s in holes):
            holes.append((x, y, r))
    plate = box((0, 0, h), (w, d, 2 * h), holes=[cylinder(2, (x, y), r) for x, y, r in holes])
    under = draw(st.sampled_from([None, "all", "half"]))
    base = () if under is None else (box((0, 0, 0), (w if under == "all" else w // 2, d, h)),)
    return base, plate, holes


@SETTINGS
@given(drilled_plates())
def test_holes_are_counted_and_their_ends_checked(case):
    base, plate, holes = case
    note = describe_cells(base, (plate,))
    (piece,) = note.pieces
    assert piece.shape == "box" and len(piece.holes) == len(holes)
    cells = (*base, plate)
    counted = {"through": 0, "blind": 0, "hole": 0}
    for circle, kind in piece.holes.items():
        top = open_end(cells, circle, piece.hi[2], 1e-3)
        bottom = open_end(cells, circle, piece.lo[2], -1e-3)
        if kind == "through":
            assert top and bottom
        elif kind == "blind":
            assert top != bottom
        counted[kind] += 1
    words = {"through": "through hole", "blind": "blind hole", "hole": "hole"}
    for kind, n in counted.items():
        if n == 1:
            assert f"a {words[kind]}" in note.text
        elif n > 1:
            assert f"{n} {words[kind]}s" in note.text
    if not holes:
        assert "hole" not in note.text
    assert note.text.startswith("plate") and ("on top" in note.text) == bool(base)


@SETTINGS
@given(
    st.integers(1, 3),
    st.lists(st.integers(2, 12), min_size=2, max_size=5),
    st.lists(st.integers(3, 25), min_size=5, max_size=5),
)
def test_coaxial_cylinders_end_to_end_are_a_stepped_shaft(axis_index, radii, lengths):
    axis = axis_index - 1
    cells, at = [], 0
    for r, length in zip(radii, lengths):
        cells.append(capped_cylinder(axis, (0, 0), r, at, at + length))
        at += length
    note = describe_cells((), cells)
    distinct = len(set(radii[: len(lengths)]))
    if distinct >= 2:
        noun = "stepped shaft" if at >= 2 * max(radii[: len(lengths)]) else "stepped disc"
        assert note.text == f"{noun}, {distinct} diameters"
    else:
        (feature,) = note.features
        (piece,) = note.pieces  # one radius: the cylinders merge into one
        assert feature.count == 1 and feature.noun in ("disc", "cylinder", "rod")
        length, diameter = piece.size(axis), 2 * radii[0]
        assert (feature.noun == "disc") == (length <= DISC * diameter)
        assert (feature.noun == "rod") == (length >= ROD * diameter)


@SETTINGS
@given(st.integers(10, 60), st.integers(10, 60), st.integers(2, 20), st.integers(1, 12), st.integers(1, 80))
def test_a_cylinder_on_its_end_is_a_boss_or_a_pin(w, d, h, r, length):
    r = min(r, (min(w, d) - 2) // 2)
    plate = box((0, 0, 0), (w, d, h))
    boss = capped_cylinder(2, (w / 2, d / 2), r, h, h + length)
    text = describe((plate,), (boss,))
    noun = "cylindrical boss" if length < ROD * 2 * r else "pin"
    assert text == f"{noun} on top"
    hanging = capped_cylinder(2, (w / 2, d / 2), r, -length, 0)
    assert describe((plate,), (hanging,)) == f"{noun} underneath"


@SETTINGS
@given(st.integers(1, 4), st.integers(1, 4), st.integers(5, 20), st.integers(5, 20), st.integers(1, 8))
def test_tiles_of_one_plate_are_one_plate(m, n, a, b, h):
    tiles = [box((a * i, b * j, 0), (a * (i + 1), b * (j + 1), h)) for i in range(m) for j in range(n)]
    note = describe_cells((), tiles)
    (piece,) = note.pieces
    assert sorted(piece.cells) == list(range(m * n))
    assert piece.lo == [0, 0, 0] and piece.hi == [a * m, b * n, h]
    assert math.isclose(piece.volume, sum(cell_volume(t) for t in tiles))


@SETTINGS
@given(st.integers(1, 60), st.integers(1, 60), st.integers(1, 60))
def test_box_nouns_follow_the_proportions(x, y, z):
    (feature,) = describe_cells((), (box((0, 0, 0), (x, y, z)),)).features
    sides = sorted([(x, 0), (y, 1), (z, 2)])
    (short, short_axis), (middle, _), (long, long_axis) = sides
    if short <= THIN * middle:
        assert feature.noun == ("plate" if short_axis == 2 else "upright plate")
    elif middle <= LONG * long:
        assert feature.noun == ("post" if long_axis == 2 else "bar")
    elif long <= CUBE * short:
        assert feature.noun == "cube"
    else:
        assert feature.noun == "block"


@SETTINGS
@given(st.sampled_from(["top", "bottom", "x-", "x+", "y+"]), st.integers(-5, 5), st.integers(-5, 5))
def test_placement_is_the_side_it_touches(side, dx, dy):
    base = box((0, 0, 0), (20, 20, 10))
    offsets = {
        "top": (dx, dy, 10),
        "bottom": (dx, dy, -6),
        "x-": (-8, dx, dy % 4),
        "x+": (20, dx, dy % 4),
        "y+": (dx, 20, 2),
    }
    o = offsets[side]
    size = {"top": (10, 10, 6), "bottom": (10, 10, 6), "x-": (8, 10, 6), "x+": (8, 10, 6), "y+": (10, 8, 6)}[side]
    block = box(o, [a + b for a, b in zip(o, size)])
    (feature,) = describe_cells((base,), (block,)).features
    assert feature.placement == {"top": "on top", "bottom": "underneath"}.get(side, "on the side")
    lo, hi = (list(iv) for iv in zip(*align(block).box))
    if side == "top":
        assert lo[2] == 10
    elif side == "bottom":
        assert hi[2] == 0


def test_a_notch_is_a_cutout_and_a_cross_hole_a_hole():
    notch = box((0, 0, 0), (20, 20, 5), holes=[cylinder(2, (0, 10), 4)])
    assert describe((), (notch,)) == "plate with a curved cutout"
    disc = Cell(capped_cylinder(2, (0, 0), 10, 0, 30).halfspaces + (Halfspace(cylinder(0, (0, 15), 3), 1),))
    assert describe((), (disc,)) == "cylinder with a through hole"
    redundant = box((0, 0, 0), (20, 20, 5), holes=[cylinder(2, (50, 50), 4)])
    assert describe((), (redundant,)) == "plate"


def test_bad_outputs_are_clear_errors():
    with pytest.raises(CsgptError, match="nothing to describe"):
        describe((), (box((0, 0, 0), (-1, 1, 1)),))
    with pytest.raises(GeometryError, match="C2 is unbounded"):
        describe((box((0, 0, 0), (1, 1, 1)),), (Cell((Halfspace(ZPlane(1.0), 1),)),))
    with pytest.raises(UnsupportedSurfaceError):
        describe((), (Cell(box((0, 0, 0), (1, 1, 1)).halfspaces + (Halfspace(Cylinder(0, 0, 0, 0.5, 1, 1, 0), -1),)),))


def test_tilted_planes_make_wedges_chamfers_and_sloped_faces():
    block = box((0, 0, 0), (40, 30, 20))
    # a wedge that only its slope closes (no plane above it, none at its thin end)
    ramp = Cell(tuple(h for h in block.halfspaces if h.sense > 0) + (Halfspace(YPlane(30), -1),))
    ramp = Cell(ramp.halfspaces + (Halfspace(Plane(0.447214, 0.0, 0.894427, 17.888544), -1),))  # x + 2 z < 40
    assert describe((), (ramp,)) == "wedge"
    corner = Cell(block.halfspaces + (Halfspace(Plane(0.57735, 0.57735, 0.57735, 46.188), -1),))  # x + y + z < 80
    assert describe((), (corner,)) == "block with a chamfer"
    deep = Cell(block.halfspaces + (Halfspace(Plane(0.707107, 0.0, 0.707107, 24.748737), -1),))  # x + z < 35
    assert describe((), (deep,)) == "block with a sloped face"
    # a tilted plane that takes nothing away is no chamfer; one that halves the box makes it a wedge
    beside = Cell(block.halfspaces + (Halfspace(Plane(0.6, 0.0, 0.8, 100.0), -1),))
    assert describe((), (beside,)) == "block"
    halved = Cell(block.halfspaces + (Halfspace(Plane(0.447214, 0.0, 0.894427, 17.888544), -1),))
    assert describe((), (halved,)) == "wedge"


def test_two_chamfered_tiles_are_not_merged():
    left = Cell(box((0, 0, 0), (20, 20, 5)).halfspaces + (Halfspace(Plane(0.6, 0.0, -0.8, -3.2), 1),))
    right = Cell(box((20, 0, 0), (40, 20, 5)).halfspaces + (Halfspace(Plane(0.6, 0.0, 0.8, 27.2), -1),))
    assert describe((), (left, right)) == "plate with a chamfer and plate with a chamfer on the side"
    assert describe((), (box((0, 0, 0), (20, 20, 5)), box((20, 0, 0), (40, 20, 5)))) == "plate"


def test_stepped_bosses_on_a_drilled_plate():
    centres = [(10 + 15 * i, 10 + 15 * j) for i in range(3) for j in range(2)]
    plate = box((0, 0, 0), (50, 35, 4), holes=[cylinder(2, c, 2) for c in centres])
    bosses = [
        cell
        for c in centres
        for cell in (capped_cylinder(2, c, 5, 4, 6, bore=2), capped_cylinder(2, c, 3.5, 6, 12, bore=2))
    ]
    assert (
        describe((), (plate, *bosses)) == "plate with 6 through holes and 6 hollow stepped bosses, 2 diameters, on top"
    )
    assert describe((plate,), bosses) == "6 hollow stepped bosses, 2 diameters, on top"


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_the_order_of_the_output_cells_does_not_matter(name):
    cells = EXAMPLES[name]().cells
    rng = np.random.default_rng(0)
    pairs = {describe(cells[:1], [cells[1:][i] for i in rng.permutation(len(cells) - 1)]) for _ in range(4)}
    wholes = {describe((), [cells[i] for i in rng.permutation(len(cells))]) for _ in range(4)}
    assert len(pairs) == len(wholes) == 1


def test_many_kinds_of_pieces_that_fill_their_box_are_that_box_with_cutouts(monkeypatch):
    from csgpt.annotate import describe as module  # the module: the package does not export the function

    xs, ys, zs = (0, 5, 12, 30), (0, 7, 30), (0, 3, 30)
    cells = [
        box((xs[i], ys[j], zs[k]), (xs[i + 1], ys[j + 1], zs[k + 1]))
        for i in range(3)
        for j in range(2)
        for k in range(2)
    ]
    cells[7] = box((5, 7, 3), (12, 30, 30), holes=[cylinder(0, (18, 16), 2)])  # i, j, k = 1, 1, 1
    assert check_part(cells).valid
    listed = describe_cells((), cells[1:])
    assert len(listed.features) == 3 and not listed.text.startswith("cube")
    monkeypatch.setattr(module, "MAX_FEATURES", 2)
    note = describe_cells((), cells[1:])
    (feature,) = note.features
    assert note.text == "cube with cutouts and a hole"
    assert feature.volume >= module.SUMMARY_FILL * 30**3 and feature.volume < 30**3
    assert describe((), cells) == "cube with a hole"  # the whole box: no cutouts
