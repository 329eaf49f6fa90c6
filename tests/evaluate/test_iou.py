"""Union volumes by inclusion-exclusion and IoU, against volumes known by construction."""

import math

import pytest

from csgpt.csg import Cell
from csgpt.csg.shapes import box, capped_cylinder
from csgpt.errors import GeometryError
from csgpt.evaluate import iou, union_volume


def test_union_of_overlapping_boxes_counts_shared_volume_once():
    a, b, c = box((0, 0, 0), (10, 10, 10)), box((5, 0, 0), (15, 10, 10)), box((8, 0, 0), (20, 10, 10))
    # x from 0 to 20, 10 x 10 across: three cells, pairwise and triple overlaps.
    assert union_volume([a, b, c]) == pytest.approx(2000.0, rel=1e-12)
    assert union_volume([a, a, a]) == pytest.approx(1000.0, rel=1e-12)
    assert union_volume([a, box((20, 0, 0), (30, 10, 10))]) == pytest.approx(2000.0, rel=1e-12)
    assert union_volume([]) == 0.0


def test_union_with_an_unbounded_cell_is_infinite():
    open_top = Cell(capped_cylinder(2, (0, 0), 1, 0, 1).halfspaces[:2])
    assert union_volume([box((0, 0, 0), (1, 1, 1)), open_top]) == math.inf


def test_too_many_terms_is_an_error_not_a_hang():
    cells = [box((0, 0, 0), (10 + i, 10, 10)) for i in range(8)]  # all nested: 255 terms
    assert union_volume(cells) == pytest.approx(1700.0, rel=1e-12)
    with pytest.raises(GeometryError, match="over 100 terms"):
        union_volume(cells, max_terms=100)


def test_iou_of_shifted_boxes():
    a, b = box((0, 0, 0), (10, 10, 10)), box((5, 0, 0), (15, 10, 10))
    result = iou([a], [b])
    assert result.value == pytest.approx(500 / 1500, rel=1e-12) and result.by == "core" and result.reason == ""
    assert iou([a], [box((20, 0, 0), (30, 10, 10))]).value == 0.0
    # The same solid cut differently on each side.
    halves = [box((0, 0, 0), (10, 5, 10)), box((0, 5, 0), (10, 10, 10))]
    assert iou(halves, [a]).value == pytest.approx(1.0, rel=1e-12)


def test_iou_needs_a_ground_truth_with_volume():
    empty = box((0, 0, 0), (0, 10, 10))
    result = iou([empty], [empty])
    assert result.value is None and result.reason == "completion and ground truth are both empty"
