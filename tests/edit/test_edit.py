"""csgpt.edit.edit and csgpt edit: what they refuse, before any model is loaded."""

import pytest

from csgpt.cli import main
from csgpt.edit import edit
from csgpt.errors import CsgptError

PLATE = "examples/simple/plate_with_hole.py"
OVERLAPPING = """import openmc
S1 = openmc.XPlane(x0=0.0)
S2 = openmc.XPlane(x0=10.0)
S3 = openmc.YPlane(y0=0.0)
S4 = openmc.YPlane(y0=10.0)
S5 = openmc.ZPlane(z0=0.0)
S6 = openmc.ZPlane(z0=10.0)
C1 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)
C2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)
"""


@pytest.mark.parametrize("instruction", ["", "  ", "make it\nthicker"])
def test_an_instruction_must_be_one_line_of_words(instruction):
    with pytest.raises(CsgptError, match="one line of words"):
        edit(PLATE, instruction, model="no/such/model")


def test_an_invalid_part_is_refused_saying_what_is_wrong():
    with pytest.raises(CsgptError, match="C1 and C2 overlap"):
        edit(OVERLAPPING, "make it thicker", model="no/such/model")


def test_a_missing_model_is_named():
    with pytest.raises(CsgptError, match="model folder no/such/model does not exist"):
        edit(PLATE, "make the hole wider", model="no/such/model")


def test_bad_settings_are_refused_before_the_part_is_read():
    with pytest.raises(CsgptError, match="num_candidates"):
        edit("no/such/part.py", "make it thicker", num_candidates=0)


def test_the_command_says_what_is_wrong(tmp_path, capsys):
    assert main(["edit", "no/such/part.py", "-i", "make it thicker", "-o", str(tmp_path)]) == 2
    assert "no such file" in capsys.readouterr().err


def test_a_part_too_large_for_the_model_is_refused_saying_so():
    pytest.importorskip("torch")
    planes = "\n".join(f"S{k + 5} = openmc.ZPlane(z0={k}.0)" for k in range(91))
    cells = "\n".join(
        f"C{k + 1} = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S{k + 5} & -S{k + 6})" for k in range(90)
    )
    stack = (
        "import openmc\nS1 = openmc.XPlane(x0=0.0)\nS2 = openmc.XPlane(x0=10.0)\nS3 = openmc.YPlane(y0=0.0)\n"
        f"S4 = openmc.YPlane(y0=10.0)\n{planes}\n{cells}\n"
    )  # 90 slabs stacked: a valid part, too long a prompt
    with pytest.raises(CsgptError, match="edits parts of up to about 14 cells, and this one has 90"):
        edit(stack, "make it thicker")


@pytest.fixture(scope="module")
def compiler():
    """The grammar compiler of the shipped edit model: its tokens are what the grammars are matched through."""
    pytest.importorskip("xgrammar")
    pytest.importorskip("torch")
    from csgpt.complete.model import load_model
    from csgpt.edit import default_edit_model_dir

    return load_model(default_edit_model_dir()).compiler


def _accepts(compiler, grammar: str, text: str) -> bool:
    import xgrammar as xgr

    matcher = xgr.GrammarMatcher(compiler.compile_grammar(grammar))
    return matcher.accept_string(text) and matcher.is_completed()


def test_an_answer_starts_with_a_remove_or_change_line_of_the_parts_own_names(compiler):
    from csgpt.edit.edit import _first_line_grammar

    grammar = _first_line_grammar(["C1", "C2"], ["S1", "S2", "S3"])
    for line in ("# remove: none\n", "# remove: C1 C2\n", "# change: S3\n", "# change: S1 S3\n"):
        assert _accepts(compiler, grammar, line), line
    for line in (
        "# remove: C3\n",
        "# remove: C2 C1\n",
        "# change: S4\n",
        "# change: C1\n",
        "# change: \n",
        "# change: S3 S1\n",  # out of order
        "# change: S1 S1\n",  # a surface twice
    ):
        assert not _accepts(compiler, grammar, line), line
    # Going back for the names at a place: only those (the place's cell C2, no surface through it).
    at = _first_line_grammar(["C2"], [])
    assert _accepts(compiler, at, "# remove: C2\n") and _accepts(compiler, at, "# remove: none\n")
    for line in ("# remove: C1\n", "# remove: C1 C2\n", "# change: S1\n"):
        assert not _accepts(compiler, at, line), line


def test_a_change_writes_the_old_numbers_and_leaves_the_model_only_the_steps(compiler):
    from csgpt.edit.edit import DEFAULT_LIMITS, _change_grammar
    from csgpt.script import read_script
    from tests.dataset.test_edits import BLOCK

    part = read_script(BLOCK.format(top=5.0, r=2.0))
    grammar = _change_grammar(part, ("S6", "S7"), DEFAULT_LIMITS)
    good = "S6 = openmc.ZPlane(z0=5.0 + 2.0)\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0 - 0.5, r=2.0)\n"
    assert _accepts(compiler, grammar, good)
    for bad in (
        "S6 = openmc.ZPlane(z0=7.0)\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0)\n",  # the new number, not the step
        "S6 = openmc.ZPlane(z0=5.0 + 2.0)\n",  # S7 left out
        "S7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=3.0)\nS6 = openmc.ZPlane(z0=5.0)\n",  # out of the line's order
        "S6 = openmc.ZPlane(z0=5.0 + 2.0)\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0)\n",  # S7 named, not moved
    ):
        assert not _accepts(compiler, grammar, bad), bad


def test_a_change_moves_numbers_only_by_steps_the_instructions_numbers_make(compiler):
    from csgpt.edit.edit import DEFAULT_LIMITS, _change_grammar
    from csgpt.edit.steps import instruction_numbers
    from csgpt.script import read_script
    from tests.dataset.test_edits import BLOCK

    part = read_script(BLOCK.format(top=5.0, r=2.0))
    numbers = instruction_numbers("make the boss 2 mm wider and the plate 8 mm thick")
    grammar = _change_grammar(part, ("S6", "S7"), DEFAULT_LIMITS, numbers)
    for good in (
        "S6 = openmc.ZPlane(z0=5.0 + 3.0)\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0 + 1.0)\n",  # 8 less 5; half of 2
        "S6 = openmc.ZPlane(z0=5.0 - 2.0)\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0 + 2.0)\n",
        "S6 = openmc.ZPlane(z0=5.0 + 6.0)\nS7 = openmc.ZCylinder(x0=5.0 - 4.0, y0=5.0, r=2.0)\n",  # 8 less 2, 8 halved
    ):
        assert _accepts(compiler, grammar, good), good
    for bad in (
        "S6 = openmc.ZPlane(z0=5.0 + 2.5)\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0)\n",  # no such step
        "S6 = openmc.ZPlane(z0=5.0)\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0 + 0.7)\n",
    ):
        assert not _accepts(compiler, grammar, bad), bad


def test_a_model_made_for_another_edit_prompt_is_refused_saying_how_to_make_it_again():
    pytest.importorskip("torch")
    from dataclasses import replace

    from csgpt.complete.model import load_model
    from csgpt.edit import default_edit_model_dir

    shipped = load_model(default_edit_model_dir())
    older = replace(shipped, card={**shipped.card, "edit_prompt_format": 0})
    with pytest.raises(CsgptError, match="made for edit prompts of format 0.*scripts/train-edit-model.sh"):
        edit(PLATE, "make the hole wider", older)
