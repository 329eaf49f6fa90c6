import json

import pytest

from csgpt.errors import CsgptError
from tests.complete.conftest import model_dir  # noqa: F401  (fixture)
from tests.train.conftest import data_dir, tiny_config  # noqa: F401  (fixtures)

pytest.importorskip("torch")
pytest.importorskip("xgrammar")

from csgpt.evaluate.run import RECORDS, EvaluateOptions, evaluate  # noqa: E402

FAST = EvaluateOptions(limit=3, num_candidates=2, max_new_tokens=48, redraws=0)


@pytest.fixture(scope="module")
def text_model_dir(data_dir, tmp_path_factory):  # noqa: F811
    from csgpt.train import train

    out = tmp_path_factory.mktemp("text-model")
    train(data_dir, out, tiny_config(max_steps=4, save_steps=4, eval_steps=4, with_text=True))
    return out


def records(out):
    return [json.loads(line) for line in (out / RECORDS).read_text().splitlines()]


def test_evaluate_writes_the_report_and_resumes(data_dir, model_dir, tmp_path):  # noqa: F811
    out = tmp_path / "report"
    summary = evaluate(data_dir, out, [("model", model_dir)], FAST, progress=False)
    for name in ("report.md", "report.json", "figure5_cell_counts.png", "figure6_same_structure.csv"):
        assert (out / name).exists(), name
    made = records(out)
    assert len(made) == 3 and {r["candidates"] for r in made} == {2}
    assert summary["table1"]["pairs"] == 3
    assert all(r["rejected"] == 2 - r["passed"] for r in made)
    assert {(r["source"], r["source_kind"]) for r in made} == {("parts", "unknown")}  # from the rows
    assert list(summary["by_source"]) == ["parts"]

    # A run killed while writing a line: the cut line is dropped and that pair is done again.
    lines = (out / RECORDS).read_text().splitlines()
    (out / RECORDS).write_text("\n".join(lines[:2]) + "\n" + lines[2][:10])
    evaluate(data_dir, out, [("model", model_dir)], FAST, progress=False)
    again = records(out)
    assert [r["index"] for r in again] == [r["index"] for r in made]
    assert [r["generated"] for r in again] == [r["generated"] for r in made]  # seeded: the same completions

    with pytest.raises(CsgptError, match="other settings"):
        evaluate(data_dir, out, [("model", model_dir)], EvaluateOptions(limit=3, num_candidates=3), progress=False)


def test_text_and_no_text_models_fill_table_3(data_dir, model_dir, text_model_dir, tmp_path):  # noqa: F811
    out = tmp_path / "both"
    evaluate(data_dir, out, [("no_text", model_dir), ("text", text_model_dir)], FAST, progress=False)
    made = records(out)
    assert sorted({r["model"] for r in made}) == ["no_text", "text"]
    assert {r["index"] for r in made if r["model"] == "text"} == {r["index"] for r in made if r["model"] == "no_text"}
    report = json.loads((out / "report.json").read_text())
    table3 = report["summary"]["table3"]["models"]
    assert sorted(table3) == ["no_text", "text"]
    assert sum(table3["text"]["pairs"]) == sum(table3["no_text"]["pairs"]) == 3


def test_bad_options_are_refused(data_dir, model_dir, tmp_path):  # noqa: F811
    with pytest.raises(CsgptError, match="--limit"):
        evaluate(data_dir, tmp_path / "x", [("model", model_dir)], EvaluateOptions(limit=0), progress=False)
    with pytest.raises(CsgptError, match="no nope pairs"):
        evaluate(data_dir, tmp_path / "y", [("model", model_dir)], EvaluateOptions(split="nope"), progress=False)


def test_every_bad_option_is_said_at_once_and_the_time_limit_holds_per_pair(data_dir, model_dir, tmp_path):  # noqa: F811
    bad = EvaluateOptions(limit=0, num_candidates=0, time_limit=-1.0)
    with pytest.raises(CsgptError) as info:
        evaluate(data_dir, tmp_path / "x", [("model", model_dir)], bad, progress=False)
    assert all(flag in str(info.value) for flag in ("--limit", "--num-candidates", "--time-limit"))
    with pytest.raises(CsgptError, match="unknown decoding settings: candidates"):
        EvaluateOptions(candidates=2)
    out = tmp_path / "late"
    options = EvaluateOptions(limit=2, num_candidates=2, time_limit=0.05)
    evaluate(data_dir, out, [("model", model_dir)], options, progress=False)
    records = [json.loads(line) for line in (out / RECORDS).read_text().splitlines()]
    assert len(records) == 2 and all(r["timed_out"] and r["seconds"] < 0.05 + 1.0 for r in records)
    run = json.loads((out / "run.json").read_text())
    assert run["options"]["decoding"]["time_limit"] == 0.05
