import pytest

from csgpt.errors import ScriptError
from csgpt.script import read_script
from csgpt.script.edits import edit_answer, edit_prompt, read_edit_answer, read_remove_line, remove_line
from tests.dataset.test_edits import BLOCK


def test_the_prompt_is_the_part_under_its_instruction():
    prompt = edit_prompt("# reuse: S1\n# text: a block\nimport openmc\nS1 = openmc.XPlane(x0=0.0)\n", " widen it ")
    assert prompt == "# edit: widen it\nimport openmc\nS1 = openmc.XPlane(x0=0.0)\n"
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
