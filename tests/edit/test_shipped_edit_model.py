"""The edit model that ships: present, trained on today's format, and editing a part the project makes."""

import json

import pytest

from csgpt.edit import default_edit_model_dir, edit
from csgpt.examples import EXAMPLES
from csgpt.script import write_script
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


def test_the_shipped_edit_model_removes_the_boss_it_is_told_to_remove():
    part = write_script(EXAMPLES["boss_plate"]().cells)  # a plate C1 and a boss C2 on it
    result = edit(part, "remove the cylindrical boss on top", num_candidates=4, time_limit=30)
    assert result.passed, result.why_none()
    assert result.removed == ("C2",) and result.added == ()
