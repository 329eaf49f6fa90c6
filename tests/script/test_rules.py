"""The format's rules, each from its one module: lines, header and reuse."""

import pytest

from csgpt.errors import ScriptError
from csgpt.examples import EXAMPLES
from csgpt.script import read_script, reuse_names, write_pair, write_script
from csgpt.script.lines import OPEN_CELL_LINE, REFERENCE, SURFACE_KEYWORDS, ends_with_cell, is_cell_line
from csgpt.script.reuse import named_surfaces, undefined_names, unused_surfaces


def test_the_writer_and_the_rules_agree_on_every_line():
    cells = EXAMPLES["manifold"]().cells
    input_text, output_text = write_pair(cells[:1], cells[1:], text="a side port")
    for line in output_text.splitlines():
        assert is_cell_line(line) == line.startswith("C")
        if is_cell_line(line):
            head = line[: line.rindex("S") + 1]  # up to the last reference's S
            assert OPEN_CELL_LINE.fullmatch(head) is not None
    assert ends_with_cell(output_text) and not ends_with_cell(output_text.rstrip("\n"))
    script = read_script(input_text)
    assert reuse_names(input_text) == [n for n, s in script.names.items() if s in script.reuse]
    assert REFERENCE.findall("+S1 & -S12") == [("+", "1"), ("-", "12")]


def test_surface_keywords_are_openmc_s_in_its_order():
    assert SURFACE_KEYWORDS["ZCylinder"] == ("x0", "y0", "r")
    assert SURFACE_KEYWORDS["Plane"] == ("a", "b", "c", "d")


def test_reuse_line_of_a_script_without_one_is_empty_and_a_bad_one_is_refused():
    assert reuse_names(write_script(EXAMPLES["boss_plate"]().cells)) == []
    with pytest.raises(ScriptError, match="not a surface"):
        reuse_names("# reuse: S1 X2\nimport openmc\n")


def test_reuse_names_and_their_use():
    script = read_script(write_script(EXAMPLES["boss_plate"]().cells))
    s1, s2 = script.names["S1"], script.names["S2"]
    assert undefined_names(script, ["S1", "S999", "T"]) == ["S999", "T"]
    assert named_surfaces(script, ["S2", "S1", "S2"]) == (s2, s1)
    used = [c for c in script.cells if s1 in c.surfaces]
    assert unused_surfaces(used, [s1]) == []
    assert unused_surfaces((), [s2, s1]) == [s2, s1]


def test_the_input_side_of_a_reuse_surface_is_where_every_input_cell_bounded_by_it_lies():
    from csgpt.csg.cells import Halfspace
    from csgpt.csg.shapes import box
    from csgpt.script.reuse import input_sides, off_side

    lower, upper = box((0, 0, 0), (10, 10, 5)), box((0, 0, 5), (10, 10, 8))  # a block in two layers
    z5, z8, x0 = lower.halfspaces[5].surface, upper.halfspaces[5].surface, lower.halfspaces[0].surface
    sides = input_sides([lower, upper], (z5, z8, x0))
    assert sides == {Halfspace(z8, -1), Halfspace(x0, 1)}  # z = 5 bounds cells on both sides: it has none
    beside = box((10, 0, 0), (20, 10, 8))  # under the top face z = 8, beside the block
    on_top = box((2, 2, 8), (8, 8, 12))
    assert off_side([on_top, beside], sides) == [(1, Halfspace(z8, -1))]


def test_a_plate_with_studs_standing_on_it_has_its_top_side_and_a_new_stud_takes_the_studs_top_as_a_bound():
    from pathlib import Path

    from csgpt.csg.cells import Cell, Halfspace
    from csgpt.csg.shapes import box
    from csgpt.csg.surfaces import ZCylinder, ZPlane
    from csgpt.script import read_script
    from csgpt.script.reuse import input_sides, off_side

    example = Path(__file__).resolve().parents[2] / "examples" / "stud_plate_base.py"
    plate = read_script(example.read_text())
    top, studs_top = Halfspace(plate.names["S4"], -1), Halfspace(plate.names["S7"], -1)  # z < 5, z < 7
    assert input_sides(plate.cells, plate.reuse) == {top, studs_top}  # the studs cover only some of z = 5
    pin = Halfspace(ZCylinder(x0=5.0, y0=5.0, r=3.0), -1)
    stud = Cell((-top, studs_top, pin))  # on the plate's top, up to the studs' top
    ring = Cell((Halfspace(ZPlane(z0=6.0), 1), studs_top, pin))  # z 6..7: under the studs' top, off the plate
    assert off_side([stud, ring], {top, studs_top}) == [(1, studs_top)]

    lower, step = box((0, 0, 0), (10, 10, 5)), box((5, 0, 5), (15, 10, 8))  # a step: both sides show faces
    z5 = lower.halfspaces[5].surface
    assert input_sides([lower, step], (z5,)) == set()
