"""csgpt evaluate --task edit: every test edit scored, a stopped run continued, the figures shipped in the card."""

import json

import pytest

from csgpt.annotate.describe import describe
from csgpt.complete.settings import DecodingConfig
from csgpt.dataset.edits import write_edit_rows
from csgpt.dataset.removals import removal_rows
from csgpt.errors import CsgptError
from csgpt.examples import EXAMPLES
from tests.helpers import write_parts_dir

pytest.importorskip("torch")
pytest.importorskip("xgrammar")


def test_edits_are_scored_and_their_figures_go_into_the_model_card(tmp_path):
    from csgpt.edit import default_edit_model_dir
    from csgpt.evaluate.edits import EditEvaluateOptions, evaluate_edits
    from csgpt.evaluate.ship import ship_model

    parts = write_parts_dir(tmp_path / "parts", {n: EXAMPLES[n]().cells for n in ("boss_plate", "bracket")})
    data = tmp_path / "data"
    write_edit_rows(removal_rows(parts, describe, test_percent=100), data, {}, name="removals")
    options = EditEvaluateOptions(limit=2, decoding=DecodingConfig(num_candidates=2, time_limit=10))
    summary = evaluate_edits(None, data, tmp_path / "eval", options, progress=False)
    records = [json.loads(line) for line in (tmp_path / "eval" / "records.jsonl").read_text().splitlines()]
    assert summary["edits"] == len(records) == 2
    for r in records:
        assert r["valid"] == (r["answer"] is not None)
        assert 0 <= r["kept"] <= r["to_keep"] and r["to_keep"] - r["kept"] == len(r["damaged"])
    assert summary["by_group"]["removals"]["edits"] == 2
    again = evaluate_edits(None, data, tmp_path / "eval", options, progress=False)  # continues: nothing left
    assert again["edits"] == 2 and len((tmp_path / "eval" / "records.jsonl").read_text().splitlines()) == 2
    shipped = ship_model(default_edit_model_dir(), tmp_path / "shipped", None, "model", tmp_path / "eval")
    card = json.loads((shipped / "csgpt.json").read_text())
    assert card["task"] == "edit" and card["edit_evaluation"]["edits"] == 2
    assert "`csgpt evaluate --task edit`" in (shipped / "README.md").read_text()
    other = EditEvaluateOptions(limit=2, decoding=options.decoding, phrasing=1)  # "take off the ...", not "remove"
    with pytest.raises(CsgptError, match="holds another run's edits"):
        evaluate_edits(None, data, tmp_path / "eval", other, progress=False)
    evaluate_edits(None, data, tmp_path / "eval-1", other, progress=False)
    said = [
        json.loads(line)["instruction"] for line in (tmp_path / "eval-1" / "records.jsonl").read_text().splitlines()
    ]
    assert len(said) == 2 and all(s.startswith("take off the ") for s in said)
