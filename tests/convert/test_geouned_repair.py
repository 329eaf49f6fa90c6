"""Repairs of GEOUNED's cells, on small cells whose right answer is known."""

import pytest

from csgpt.csg import Cell, Halfspace, XCylinder, XPlane, YPlane, ZPlane, cell_volume, check_part

pytest.importorskip("OCP")

from csgpt.cad.checks import KernelCells  # noqa: E402
from csgpt.cad.solids import cell_solid, fuse, shape_volume  # noqa: E402
from csgpt.convert.geouned_repair import continue_tangent_faces, separate_solids  # noqa: E402


def box(x: tuple[float, float], y: tuple[float, float], z: tuple[float, float]) -> tuple[Halfspace, ...]:
    return (
        Halfspace(XPlane(x[0]), 1),
        Halfspace(XPlane(x[1]), -1),
        Halfspace(YPlane(y[0]), 1),
        Halfspace(YPlane(y[1]), -1),
        Halfspace(ZPlane(z[0]), 1),
        Halfspace(ZPlane(z[1]), -1),
    )


# A half-round edge: the cylinder y0=3, z0=3, r=3 touches the bottom z=0 along y=3, and the
# bottom face runs on flat to y=0. GEOUNED's piece is the inside of the cylinder, which loses
# the corner between the cylinder and the bottom on the flat side.
ROUND = Halfspace(XCylinder(y0=3.0, z0=3.0, r=3.0), -1)
PIECE = Cell(box((0, 10), (0, 6), (0, 2)) + (ROUND,))


def test_a_lost_corner_beside_a_tangent_face_is_added_where_the_cad_solid_fills_it():
    flat = Cell(box((0, 10), (0, 3), (0, 2)))
    round_side = Cell(box((0, 10), (3, 6), (0, 2)) + (ROUND,))
    cad = fuse(cell_solid(flat), cell_solid(round_side))
    kernel = KernelCells([PIECE])
    cells, added = continue_tangent_faces([PIECE], cad, kernel)
    assert added == 1 and cells[0] == PIECE
    corner = cells[1]
    assert Halfspace(YPlane(3.0), -1) in corner.halfspaces and -ROUND in corner.halfspaces
    report = check_part(cells)
    assert report.overlap_free
    assert sum(report.volumes) == pytest.approx(shape_volume(cad), rel=1e-7)


def test_no_corner_is_added_where_the_cad_solid_has_none():
    cells, added = continue_tangent_faces([PIECE], cell_solid(PIECE), KernelCells([PIECE]))
    assert added == 0 and cells == [PIECE]


def test_overlapping_cells_of_two_solids_are_cut_apart_and_keep_their_union():
    a, b = Cell(box((0, 10), (0, 10), (0, 10))), Cell(box((5, 15), (0, 10), (0, 10)))
    cells, solids, cut = separate_solids([a, b], [0, 1], KernelCells([a, b]))
    assert cut == 1 and sorted(solids) == [0, 1]
    report = check_part(cells)
    assert report.overlap_free and sum(report.volumes) == pytest.approx(1500.0)


def test_overlapping_cells_of_one_solid_are_left_for_verification_to_reject():
    a, b = Cell(box((0, 10), (0, 10), (0, 10))), Cell(box((5, 15), (0, 10), (0, 10)))
    cells, _, cut = separate_solids([a, b], [0, 0], KernelCells([a, b]))
    assert cut == 0 and cells == [a, b]
    assert cell_volume(a & b) == pytest.approx(500.0)
