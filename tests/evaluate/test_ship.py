import json

import pytest

from tests.complete.conftest import model_dir  # noqa: F401  (fixture)
from tests.train.conftest import data_dir  # noqa: F401  (fixture)

pytest.importorskip("torch")
pytest.importorskip("xgrammar")


def test_a_shipped_model_carries_its_evaluation_and_completes(data_dir, model_dir, tmp_path):  # noqa: F811
    from csgpt.complete import load_model
    from csgpt.errors import CsgptError
    from csgpt.evaluate.run import EvaluateOptions, evaluate
    from csgpt.evaluate.ship import main, ship_model

    evaluate(
        data_dir,
        tmp_path / "eval",
        [("no_text", model_dir)],
        EvaluateOptions(limit=2, num_candidates=1, max_new_tokens=16),
        progress=False,
    )
    shipped = ship_model(model_dir, tmp_path / "shipped", tmp_path / "eval", "no_text")
    assert not (shipped / "checkpoints").exists()
    card = json.loads((shipped / "csgpt.json").read_text())
    assert card["evaluation"]["table1"]["pairs"] == 2
    assert "## Evaluation" in (shipped / "README.md").read_text()
    assert load_model(shipped).with_text is False
    with pytest.raises(CsgptError, match="no records of model 'text'"):
        ship_model(model_dir, tmp_path / "other", tmp_path / "eval", "text")
    with pytest.raises(SystemExit, match="tagged no_text: name one with --tag"):  # the command says so, no traceback
        main([str(model_dir), str(tmp_path / "other"), "--evaluation", str(tmp_path / "eval"), "--tag", "text"])
    assert not (tmp_path / "other").exists()


def test_several_evaluations_are_taken_together_with_a_column_per_source(data_dir, model_dir, tmp_path):  # noqa: F811
    from csgpt.evaluate.run import EvaluateOptions, evaluate
    from csgpt.evaluate.ship import ship_model

    for name, limit in (("a", 2), ("b", 1)):
        options = EvaluateOptions(limit=limit, num_candidates=1, max_new_tokens=16, seed=limit)
        evaluate(data_dir, tmp_path / name, [("no_text", model_dir)], options, progress=False)
    shipped = ship_model(model_dir, tmp_path / "shipped", [tmp_path / "a", tmp_path / "b"], "no_text")
    card = json.loads((shipped / "csgpt.json").read_text())
    assert card["evaluation"]["table1"]["pairs"] == 3 and len(card["evaluation"]["runs"]) == 2
    assert card["evaluation"]["by_source"]
    assert "By source" in (shipped / "README.md").read_text()


def test_a_card_says_whether_the_model_was_trained_from_scratch_or_further_from_another():
    from csgpt.evaluate.ship import _about

    def about(base):
        return "\n".join(_about({"config": {"base_model": base}, "prompt": {"with_text": False}}))

    assert "trained from scratch" in about(None)
    further = about("models/first")
    assert "trained further with `csgpt train` from `models/first`" in further and "from scratch" not in further
