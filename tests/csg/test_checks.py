import pytest

from csgpt.csg import Cell, Part, check_part, components
from csgpt.csg.shapes import box, capped_cylinder
from csgpt.examples import EXAMPLES


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_every_example_is_a_valid_part(name):
    result = check_part(EXAMPLES[name]())
    assert result.valid, result


def test_overlapping_disconnected_and_unbounded_parts_are_caught():
    a = box((0, 0, 0), (10, 10, 10))
    result = check_part(Part((a, box((5, 5, 5), (15, 15, 15)), box((20, 0, 0), (30, 10, 10)))))
    assert result.overlaps == {(0, 1): 125}
    assert result.components == ((0, 1), (2,))
    assert not result.connected and not result.overlap_free and not result.valid
    open_cell = capped_cylinder(2, (5, 5), 2, 10, 20)
    open_cell = Cell(open_cell.halfspaces[:2])  # drop the top cap
    result = check_part(Part((a, open_cell)))
    assert result.bounded == (True, False) and not result.cells_valid


def test_components():
    assert components(4, [(0, 2), (3, 2)]) == [[0, 2, 3], [1]]
    assert components(0, []) == []
