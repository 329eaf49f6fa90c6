"""The edit model that ships: present, trained on today's format, and editing a part the project makes."""

import json
from pathlib import Path

import pytest

from csgpt.cad.checks import check_cells
from csgpt.csg.surfaces import ZCylinder
from csgpt.edit import default_edit_model_dir, edit
from csgpt.script.edits import EDIT_PROMPT_FORMAT
from csgpt.train.prompts import PROMPT_FORMAT, format_fingerprint

pytest.importorskip("torch")
pytest.importorskip("xgrammar")


def test_the_shipped_edit_model_matches_the_current_script_format():
    card = json.loads((default_edit_model_dir() / "csgpt.json").read_text())
    assert card["prompt_format"] == PROMPT_FORMAT
    assert card["prompt"]["fingerprint"] == format_fingerprint(), (
        "the script writer or the prompt changed since this model was trained: retrain it with "
        "scripts/train-edit-model.sh"
    )
    assert card["task"] == "edit" and card["edit_evaluation"]["edits"] > 0
    assert card["edit_prompt_format"] == EDIT_PROMPT_FORMAT, (
        "the edit prompt's layout changed since this model was evaluated: retrain it with scripts/train-edit-model.sh"
    )


EXAMPLES_DIR = Path(__file__).resolve().parents[2] / "examples" / "edit"


def test_the_shipped_edit_model_removes_the_boss_it_is_told_to_remove():
    result = edit(EXAMPLES_DIR / "pillow_block.py", "remove the boss", num_candidates=4, time_limit=30)
    assert result.passed, result.why_none()
    assert result.removed == ("C1",) and result.added == ()  # the boss is C1; the housing and plinth stay


def test_the_shipped_edit_model_adds_a_hole_to_a_bracket_base():
    result = edit(EXAMPLES_DIR / "l_bracket.py", "add a hole in the base", num_candidates=4, time_limit=30)
    assert result.passed, result.why_none()
    assert result.removed == ("C2",)  # the base; the upright C1 is kept as it was
    (base,) = result.added
    assert any(isinstance(s, ZCylinder) for s in base.surfaces)  # rebuilt around a vertical hole
    assert check_cells(result.cells).connected


def test_the_edit_command_writes_the_part_before_and_after(tmp_path, capsys):
    from csgpt.cli import main
    from csgpt.edit.outputs import EDIT_FILES
    from csgpt.script import read_script_file

    out = tmp_path / "out"
    args = ["edit", str(EXAMPLES_DIR / "pillow_block.py"), "-i", "remove the boss", "-o", str(out)]
    assert main([*args, "--num-candidates", "4", "--time-limit", "30"]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(EDIT_FILES)  # nothing staged left behind
    before, after = read_script_file(out / "before.py").cells, read_script_file(out / "after.py").cells
    assert len(before) == 4 and after == before[1:]  # the boss C1 gone, the rest as it was
    report = json.loads((out / "report.json").read_text())
    assert report["passed"] and report["removed"] == ["C1"]
    assert "best: removed C1 of 4 cells, added 0" in capsys.readouterr().out


def test_the_shipped_edit_model_narrows_the_bolt_holes_by_changing_their_cylinders_alone():
    result = edit(
        EXAMPLES_DIR / "pillow_block.py", "make the bolt holes 2 mm narrower", num_candidates=4, time_limit=30
    )
    assert result.passed, result.why_none()
    assert result.changed == ("S6", "S7", "S8", "S9")  # the four bolt holes, nothing else
    before = {s for c in result.before.cells for s in c.surfaces}
    after = {s for c in result.cells for s in c.surfaces}
    assert sorted((type(s), s.r) for s in after - before) == [(ZCylinder, 3.0)] * 4  # each radius 1 mm smaller
    assert sorted(s.r for s in before - after) == [4.0] * 4  # the old holes gone, every other surface as it was


def test_the_shipped_edit_model_widens_the_one_hole_an_instruction_places():
    # The part is moved 10 mm along x first: the place is in the part's own frame, as its file has it.
    from csgpt.dataset.canonical import shifted
    from csgpt.script import read_script, write_script

    part = read_script((EXAMPLES_DIR / "pillow_block.py").read_text())
    moved = write_script(shifted(part.cells, (10.0, 0.0, 0.0)))
    result = edit(moved, "make the bolt hole at (x=102.0, y=40.0) 2 mm wider", num_candidates=4, time_limit=30)
    assert result.passed, result.why_none()
    assert result.changed == ("S9",)  # the hole at (92, 40) in the prompt's frame, no other
    after = {s for c in result.own_frame(result.cells) for s in c.surfaces}
    assert ZCylinder(x0=102.0, y0=40.0, r=5.0) in after  # 1 mm more radius, back in the part's own frame
