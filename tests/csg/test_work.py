"""The work of the checks is bounded: parts within the reader's limits are refused, never left to run."""

from __future__ import annotations

import time

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from csgpt.csg import Cell, Halfspace, check_part
from csgpt.csg.checks import _box_pairs
from csgpt.csg.shapes import box, cylinder
from csgpt.csg.work import MAX_CYLINDERS_PER_CELL, WorkLimitError, bounded, spend, spent
from csgpt.errors import GeometryError


def crossed_holes(holes_per_axis: int, shift: int = 0) -> Cell:
    """A 20 mm cube drilled along all three axes by holes that cross one another."""
    halfspaces = list(box((0, 0, 0), (20, 20, 20)).halfspaces)
    for axis in range(3):
        for i in range(holes_per_axis):
            centre = (3 + 14 * i / max(1, holes_per_axis - 1), 10 + (i + shift) % 3)
            halfspaces.append(Halfspace(cylinder(axis, centre, 2.5 + 0.3 * i), 1))
    return Cell(tuple(halfspaces))


def test_a_cell_with_too_many_cylinders_is_refused_at_once():
    # 5 cells of 63 crossing holes: a script of a few kilobytes that took half a minute to check.
    part = [crossed_holes(21, k) for k in range(5)]
    start = time.process_time()
    with pytest.raises(WorkLimitError, match=f"cell C1 has 63 cylinders.*at most {MAX_CYLINDERS_PER_CELL}"):
        check_part(part)
    assert time.process_time() - start < 1.0


def test_checks_beyond_their_budget_are_refused_and_within_it_run():
    part = [crossed_holes(2), crossed_holes(2, 1)]
    with pytest.raises(WorkLimitError, match="the exact checks of the part need more than 100 units"):
        check_part(part, budget=100)
    assert check_part(part).volumes[0] > 0.0
    assert issubclass(WorkLimitError, GeometryError)  # what the completion counts as a cell it cannot judge


def test_an_inner_budget_spends_from_the_outer_one():
    with bounded("outer", 10):
        with bounded("inner", 10**9):
            spend(4)
        assert spent() == 4
        with pytest.raises(WorkLimitError, match="outer"):
            spend(7)
    spend(10**9)  # no budget in force: nothing is counted


Interval = tuple[float, float]
intervals = st.tuples(st.integers(0, 50), st.integers(0, 10)).map(lambda t: (float(t[0]), float(t[0] + t[1])))


@settings(max_examples=200, deadline=None)
@given(st.lists(intervals, max_size=30))
def test_the_sweep_finds_exactly_the_pairs_whose_boxes_meet_along_x(xs: list[Interval]) -> None:
    boxes = [(x, (0.0, 1.0), (0.0, 1.0)) for x in xs]
    expected = [
        (i, j) for i in range(len(xs)) for j in range(i + 1, len(xs)) if xs[i][0] <= xs[j][1] and xs[j][0] <= xs[i][1]
    ]
    assert _box_pairs(boxes) == expected
