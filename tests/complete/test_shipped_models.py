"""The default models that ship in the package: present, small, and trained on today's format."""

import json

import pytest

from csgpt.complete import default_model_dir
from csgpt.train.prompts import PROMPT_FORMAT, format_fingerprint

pytest.importorskip("torch")
pytest.importorskip("xgrammar")

KINDS = {"no-text": False, "text": True}


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_a_shipped_model_matches_the_current_script_format(kind):
    folder = default_model_dir(KINDS[kind])
    card = json.loads((folder / "csgpt.json").read_text())
    assert card["prompt_format"] == PROMPT_FORMAT
    assert card["prompt"]["fingerprint"] == format_fingerprint(), (
        "the script writer or the prompt changed since this model was trained: "
        "retrain it with scripts/train-default-models.sh"
    )
    assert card["prompt"]["with_text"] is KINDS[kind]
    assert card["evaluation"]["table1"]["pairs"] > 0


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_a_shipped_tokenizer_splits_text_as_the_tokenizer_code_does(kind):
    from tokenizers import Tokenizer

    from csgpt.train.tokenizer import _pre_tokenizer

    folder = default_model_dir(KINDS[kind])
    card = json.loads((folder / "csgpt.json").read_text())
    shipped = Tokenizer.from_file(str(folder / "tokenizer.json")).pre_tokenizer
    current = _pre_tokenizer(card["config"]["pretokenizer"])
    sample = "S12 = openmc.ZCylinder(x0=20.5, y0=10.0, r=6.0)\nC3 = openmc.Cell(region=-S12 & +S6)\n"
    assert shipped.pre_tokenize_str(sample) == current.pre_tokenize_str(sample)


def test_the_shipped_models_fit_the_size_budget():
    total = sum(p.stat().st_size for kind in KINDS.values() for p in default_model_dir(kind).iterdir())
    assert total < 30e6


def test_the_default_model_completes_the_stud_plate_example():
    from pathlib import Path

    from csgpt.complete import complete

    example = Path(__file__).resolve().parents[2] / "examples" / "stud_plate_base.py"
    for seed in range(4):  # a sampled model may miss on one seed; the stud plate passed 3 of 4 when shipped
        result = complete(example, seed=seed)
        if result.best is not None:
            break
    assert result.best is not None, result.why_none()
    assert all(result.checks.values()) and len(result.cells) >= 1
