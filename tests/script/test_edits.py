import pytest

from csgpt.dataset.edits import cell_key
from csgpt.errors import ScriptError
from csgpt.script import read_script
from csgpt.script.edits import (
    change_answer,
    change_value,
    edit_answer,
    edit_prompt,
    read_change_line,
    read_edit_answer,
    read_remove_line,
    remove_line,
    surface_changes,
)
from tests.dataset.test_edits import BLOCK


def test_the_prompt_is_the_part_under_its_instruction():
    prompt = edit_prompt("# reuse: S1\n# text: a block\nimport openmc\nS1 = openmc.XPlane(x0=0.0)\n", " widen it ")
    assert prompt == "import openmc\nS1 = openmc.XPlane(x0=0.0)\n# edit: widen it\n"  # the instruction last
    for bad in ("", "   ", "two\nlines"):
        with pytest.raises(ScriptError, match="one line of words"):
            edit_prompt("import openmc\n", bad)


def test_remove_lines_name_cells_ascending_or_none():
    assert remove_line([4, 1]) == "# remove: C2 C5"
    assert remove_line([]) == "# remove: none"
    assert read_remove_line("# remove: C2 C5\n", 5) == (1, 4)
    assert read_remove_line("# remove: none", 5) == ()
    for bad, why in [
        ("# remove: C6", "not a cell C1..C5"),
        ("# remove: S2", "not a cell"),
        ("# remove: C2 C2", "a cell twice"),
        ("# remove:", "names no cell"),
        ("S1 = openmc.XPlane(x0=0.0)", "starts with"),
    ]:
        with pytest.raises(ScriptError, match=why):
            read_remove_line(bad, 5)


def test_an_answer_reads_back_as_the_part_after_the_edit():
    before = read_script(BLOCK.format(top=5.0, r=2.0))
    after = read_script(BLOCK.format(top=5.0, r=3.0))
    text = edit_answer(before.cells, [1], after.cells[1:])
    assert text.startswith("# remove: C2\nS9 = openmc.ZCylinder(x0=5.0, y0=5.0, r=3.0)\nC3 = openmc.Cell(")
    answer = read_edit_answer(text, before)
    assert answer.removed == (1,)
    assert answer.cells == after.cells
    removal = read_edit_answer("# remove: C2\n", before)
    assert removal.cells == before.cells[:1] and removal.added.cells == ()
    with pytest.raises(ScriptError):
        read_edit_answer("# remove: C2\nC3 = openmc.Cell(region=-S99)\n", before)  # no such surface


def test_a_changed_number_is_the_old_one_and_its_step():
    assert change_value(10.0, 10.0) == "10.0"
    assert change_value(10.0, 15.0) == "10.0 + 5.0"
    assert change_value(2.5, 1.5) == "2.5 - 1.0"
    assert change_value(0.1, 0.3) == "0.1 + 0.2"  # the step as written, not 0.19999999999999998


def test_an_edit_that_only_moves_surfaces_is_answered_by_a_change():
    before = read_script(BLOCK.format(top=5.0, r=2.0))
    after = read_script(BLOCK.format(top=7.0, r=3.0))  # the plate 2 mm thicker, the boss wider
    changed = surface_changes(before, after)
    assert changed is not None and sorted(changed) == ["S6", "S7"]
    text = change_answer(before, changed)
    assert text == (
        "# change: S6 S7\nS6 = openmc.ZPlane(z0=5.0 + 2.0)\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0 + 1.0)\n"
    )
    answer = read_edit_answer(text, before)
    assert answer.changed == ("S6", "S7") and answer.removed == (0, 1)  # both cells use a changed surface
    assert sorted(map(cell_key, answer.cells)) == sorted(map(cell_key, after.cells))
    only_boss = read_edit_answer("# change: S7\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0 + 1.0)\n", before)
    assert only_boss.kept.cells == before.cells[:1] and only_boss.removed == (1,)


def test_parts_that_differ_in_more_than_numbers_are_no_change():
    before = read_script(BLOCK.format(top=5.0, r=2.0))
    assert surface_changes(before, before) is None  # nothing differs
    fewer = read_script(BLOCK.format(top=5.0, r=2.0).split("S7 =")[0])  # the boss gone
    assert surface_changes(before, fewer) is None
    flipped = read_script(BLOCK.format(top=5.0, r=2.0).replace("-S7 & +S6", "+S7 & +S6"))  # a ring, not a boss
    assert surface_changes(before, flipped) is None
    retyped = read_script(BLOCK.format(top=5.0, r=2.0).replace("ZPlane(z0=15.0)", "XPlane(x0=15.0)"))
    assert surface_changes(before, retyped) is None


def test_a_change_that_does_not_read_is_refused_with_its_place():
    before = read_script(BLOCK.format(top=5.0, r=2.0))
    assert read_change_line("# change: S7 S6", before) == ("S7", "S6")
    for bad, why in [
        ("# change: S6 S6", "a surface twice"),
        ("# change: S9", "not a surface of the part"),
        ("# change: C1", "not a surface of the part"),
        ("# change:", "names no surface"),
    ]:
        with pytest.raises(ScriptError, match=why):
            read_change_line(bad, before)
    for bad, why in [
        ("# change: S6\n", "names 1 surfaces and writes 0 lines"),
        ("# change: S6\nS6 = openmc.XPlane(x0=5.0 + 2.0)\n", "as openmc.ZPlane"),
        ("# change: S6\nS7 = openmc.ZPlane(z0=5.0 + 2.0)\n", "write S6 again"),
        ("# change: S6\nS6 = openmc.ZPlane(z0=5.0 * 2.0)\n", "z0=<number>"),
        ("# change: S6\nS6 = openmc.ZPlane(z0=5.0 + \u0663.0)\n", "z0=<number>"),  # an Arabic-Indic 3
        ("# change: S7\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0)\n", "takes x0, y0, r"),
        ("# change: S7\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0 - 3.0)\n", "radius must be positive"),
        ("# change: S6\nS6 = openmc.ZPlane(z0=5.0)\nC3 = openmc.Cell(region=-S6)\n", "writes 2 lines"),
    ]:
        with pytest.raises(ScriptError, match=why):
            read_edit_answer(bad, before)
