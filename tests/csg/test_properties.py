"""Property tests of the fast checks on random cells of a small integer grid.

The grid is small on purpose: planes and cylinders on it meet in every degenerate way (shared
faces, tangent cylinders, cylinders tangent to planes, empty and unbounded cells).
"""

from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, reject, settings
from hypothesis import strategies as st

from csgpt.csg import (
    Cell,
    Halfspace,
    Plane,
    XCylinder,
    XPlane,
    YCylinder,
    YPlane,
    ZCylinder,
    ZPlane,
    cell_volume,
    check_part,
    contact_area,
    is_bounded,
    overlap_volume,
    tolerances,
)
from csgpt.csg.aligned import align
from csgpt.csg.checks import PartCheck

HAS_KERNEL = importlib.util.find_spec("OCP") is not None
PLANES = (XPlane, YPlane, ZPlane)
CYLINDERS = (XCylinder, YCylinder, ZCylinder)
GRID = 6


@st.composite
def grid_cells(draw: st.DrawFn, open_sides: bool = True) -> Cell:
    """A box of grid planes (a side left open now and then) with up to two grid cylinders, inside or outside."""
    halfspaces = []
    for axis in range(3):
        lo = draw(st.integers(0, GRID - 1))
        hi = draw(st.integers(lo + 1, GRID))
        for offset, sense in ((lo, 1), (hi, -1)):
            if not open_sides or draw(st.integers(0, 5)) > 0:
                halfspaces.append(Halfspace(PLANES[axis](offset), sense))
    for _ in range(draw(st.integers(0, 2))):
        axis = draw(st.integers(0, 2))
        surface = CYLINDERS[axis](draw(st.integers(0, GRID)), draw(st.integers(0, GRID)), draw(st.integers(1, 3)))
        halfspaces.append(Halfspace(surface, draw(st.sampled_from((-1, 1)))))
    assume(halfspaces)
    return Cell(tuple(halfspaces))


def _verdicts(check: PartCheck) -> tuple[bool, bool, tuple[bool, ...], tuple[bool, ...]]:
    """(overlap, touching, each cell empty, each cell bounded) of a two-cell check."""
    overlap = (0, 1) in check.overlaps
    touching = overlap or (0, 1) in check.contacts
    return overlap, touching, tuple(v <= tolerances.VOLUME for v in check.volumes), check.bounded


@pytest.mark.skipif(not HAS_KERNEL, reason="the reference checks need the CAD kernel: pip install 'csgpt[cad]'")
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(grid_cells(), grid_cells())
def test_fast_verdicts_agree_with_the_kernel(a: Cell, b: Cell) -> None:
    """Same verdicts as the kernel's reference checks, wherever the kernel can tell."""
    from csgpt.cad.reference import reference_check_part
    from csgpt.errors import GeometryError

    try:
        reference = reference_check_part([a, b])
    except GeometryError:
        reject()  # the kernel's runs disagree: no reference to compare with
    assert _verdicts(check_part([a, b])) == _verdicts(reference)


def _close(x: float, y: float) -> bool:
    return math.isclose(x, y, rel_tol=1e-7, abs_tol=tolerances.VOLUME)


@settings(max_examples=200, deadline=None)
@given(grid_cells(), grid_cells())
def test_overlap_is_symmetric_and_at_most_either_volume(a: Cell, b: Cell) -> None:
    shared = overlap_volume(a, b)
    assert _close(shared, overlap_volume(b, a)) or shared == overlap_volume(b, a) == math.inf
    assert shared <= min(cell_volume(a), cell_volume(b)) + tolerances.VOLUME


@settings(max_examples=100, deadline=None)
@given(grid_cells())
def test_a_cell_overlaps_itself_by_its_volume(a: Cell) -> None:
    assert overlap_volume(a, a) == cell_volume(a)


@settings(max_examples=200, deadline=None)
@given(grid_cells(), grid_cells())
def test_contact_area_is_symmetric(a: Cell, b: Cell) -> None:
    area = contact_area(a, b)
    assert _close(area, contact_area(b, a)) or area == contact_area(b, a) == math.inf


@settings(max_examples=100, deadline=None)
@given(grid_cells(open_sides=False), st.integers(0, 2**32 - 1))
def test_volume_agrees_with_monte_carlo(a: Cell, seed: int) -> None:
    _assert_volume_is_sampled(a, seed)


def _assert_volume_is_sampled(a: Cell, seed: int) -> None:
    """The volume lies within five standard errors of a sampled estimate over the cell's box."""
    assert is_bounded(a)
    box = np.array(align(a).box)
    assume(np.all(box[:, 1] > box[:, 0]))
    samples = 20_000
    points = np.random.default_rng(seed).uniform(box[:, 0], box[:, 1], size=(samples, 3))
    share = float(np.mean(a.contains(points)))
    box_volume = float(np.prod(box[:, 1] - box[:, 0]))
    sigma = box_volume * math.sqrt(max(share * (1.0 - share), 1.0 / samples) / samples)
    assert abs(share * box_volume - cell_volume(a)) <= 5.0 * sigma


def test_cells_emptied_along_an_open_axis_have_no_volume_and_no_contact() -> None:
    # The rectangle y in [4, 5], z in [4, 6] lies inside XCylinder(y0=3, z0=5, r=3): empty for every x.
    empty = Cell(
        (
            Halfspace(YPlane(4), 1),
            Halfspace(YPlane(5), -1),
            Halfspace(ZPlane(4), 1),
            Halfspace(ZPlane(6), -1),
            Halfspace(ZCylinder(2, 3, 3), 1),
            Halfspace(XCylinder(3, 5, 3), 1),
        )
    )
    assert is_bounded(empty)
    assert cell_volume(empty) == 0.0
    # For x >= 0, z in [0, 1], outside YCylinder(x0=0, z0=0, r=2) leaves nothing below x = 1.
    a = Cell((Halfspace(XPlane(1), -1), Halfspace(XCylinder(0, 0, 1), 1)))
    b = Cell(
        (Halfspace(XPlane(0), 1), Halfspace(ZPlane(0), 1), Halfspace(ZPlane(1), -1), Halfspace(YCylinder(0, 0, 2), 1))
    )
    assert overlap_volume(a, b) == 0.0
    # At z = 5 the band of XCylinder(y0=1, z0=5, r=1) covers y in [0, 1]: the cells meet on a line only.
    c = Cell(
        (
            Halfspace(XPlane(1), 1),
            Halfspace(YPlane(0), 1),
            Halfspace(YPlane(1), -1),
            Halfspace(ZPlane(3), 1),
            Halfspace(ZPlane(5), -1),
            Halfspace(XCylinder(1, 5, 1), 1),
        )
    )
    d = Cell((Halfspace(YPlane(0), 1), Halfspace(ZPlane(5), 1), Halfspace(ZPlane(6), -1)))
    assert contact_area(c, d) == 0.0


# Cells with tilted planes: the grid cells above, cut by up to two planes whose normals are
# small integer vectors (45-degree chamfers, 3-4-5 slopes, planes against all three axes).
NORMALS = ((1, 1, 0), (1, 0, 1), (0, 1, 1), (3, 4, 0), (4, 0, -3), (1, 1, 1), (1, -2, 2), (0, 4, 3))


@st.composite
def tilted_cells(draw: st.DrawFn, open_sides: bool = True) -> Cell:
    """A grid cell cut by one or two tilted planes through grid points."""
    cell = draw(grid_cells(open_sides))
    planes = []
    for _ in range(draw(st.integers(1, 2))):
        a, b, c = draw(st.sampled_from(NORMALS))
        point = [draw(st.integers(0, GRID)) for _ in range(3)]
        planes.append(
            Halfspace(Plane(a, b, c, a * point[0] + b * point[1] + c * point[2]), draw(st.sampled_from((-1, 1))))
        )
    return Cell(cell.halfspaces + tuple(planes))


@settings(max_examples=150, deadline=None)
@given(tilted_cells(open_sides=False), st.integers(0, 2**32 - 1))
def test_tilted_volume_agrees_with_monte_carlo(a: Cell, seed: int) -> None:
    _assert_volume_is_sampled(a, seed)


@settings(max_examples=150, deadline=None)
@given(tilted_cells(), st.sampled_from(NORMALS), st.integers(0, GRID), st.integers(0, GRID), st.integers(0, GRID))
def test_a_tilted_cut_splits_volume_and_its_faces_meet(
    a: Cell, normal: tuple[int, int, int], x: int, y: int, z: int
) -> None:
    """Both sides of a plane add up to the cell, and they face each other over the cut's area."""
    plane = Plane(*normal, normal[0] * x + normal[1] * y + normal[2] * z)
    below, above = Cell(a.halfspaces + (Halfspace(plane, -1),)), Cell(a.halfspaces + (Halfspace(plane, 1),))
    whole = cell_volume(a)
    if math.isinf(whole):
        assert math.isinf(cell_volume(below)) or math.isinf(cell_volume(above))
        return
    assert _close(cell_volume(below) + cell_volume(above), whole)
    assert overlap_volume(below, above) <= tolerances.VOLUME
    assert _close(contact_area(below, above), contact_area(above, below))


@settings(max_examples=150, deadline=None)
@given(tilted_cells(), tilted_cells())
def test_tilted_overlap_is_symmetric_and_at_most_either_volume(a: Cell, b: Cell) -> None:
    shared = overlap_volume(a, b)
    assert _close(shared, overlap_volume(b, a)) or shared == overlap_volume(b, a) == math.inf
    assert shared <= min(cell_volume(a), cell_volume(b)) + tolerances.VOLUME


@settings(max_examples=100, deadline=None)
@given(tilted_cells(open_sides=False))
def test_a_plane_written_either_way_round_is_the_same_cell(a: Cell) -> None:
    """``-S`` of ``Plane(a, b, c, d)`` is ``+S`` of ``Plane(-a, -b, -c, -d)``, and a scaled plane is the same plane."""
    flipped = []
    for h in a.halfspaces:
        s = h.surface
        if isinstance(s, Plane):
            flipped.append(Halfspace(Plane(-2.0 * s.a, -2.0 * s.b, -2.0 * s.c, -2.0 * s.d), -h.sense))
        else:
            flipped.append(h)
    assert _close(cell_volume(Cell(tuple(flipped))), cell_volume(a))


@pytest.mark.skipif(not HAS_KERNEL, reason="the reference checks need the CAD kernel: pip install 'csgpt[cad]'")
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tilted_cells(), tilted_cells())
def test_tilted_verdicts_agree_with_the_kernel(a: Cell, b: Cell) -> None:
    """Same verdicts as the kernel's reference checks, wherever the kernel can tell."""
    from csgpt.cad.reference import reference_check_part
    from csgpt.errors import GeometryError

    try:
        reference = reference_check_part([a, b])
    except GeometryError:
        reject()
    assert _verdicts(check_part([a, b])) == _verdicts(reference)
