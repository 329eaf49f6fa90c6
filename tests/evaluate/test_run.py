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


@pytest.fixture
def described(data_dir, tmp_path):  # noqa: F811
    """A copy of the data whose test split holds the describer's notes."""
    import shutil

    from csgpt.annotate.annotate import AnnotateOptions, annotate_dataset

    copy = tmp_path / "described"
    shutil.copytree(data_dir, copy)
    annotate_dataset(copy, AnnotateOptions(splits=("test",)), progress=False)
    return copy


def test_held_out_phrasings_prompt_the_text_model_and_are_judged_against_the_describers_note(
    described, text_model_dir, tmp_path
):
    from csgpt.annotate.annotate import annotate_row
    from csgpt.annotate.following import text_following
    from csgpt.dataset.build import iter_rows

    tests = list(iter_rows(described, "test"))
    heldout = EvaluateOptions(limit=3, num_candidates=2, max_new_tokens=48, redraws=0, text_phrasing="heldout")
    summary = evaluate(described, tmp_path / "heldout", [("model", text_model_dir)], heldout, progress=False)
    assert summary["text_phrasing"] == "heldout"
    report = json.loads((tmp_path / "heldout" / "report.json").read_text())
    assert report["identity"]["text phrasing"].startswith("heldout")
    made = records(tmp_path / "heldout")
    assert len(made) == 3
    for r in made:
        row = tests[r["index"]]
        assert r["text"] == row["text"] == annotate_row(row)  # judged against the describer's note
        assert r["prompt_text"] == annotate_row(row, "heldout") != r["text"]
        judged = r["text_following"]["matched"] + r["text_following"]["missing"]
        assert sorted(judged) == sorted(text_following(row["input"], None, r["text"])["missing"])

    plain = evaluate(described, tmp_path / "describer", [("model", text_model_dir)], FAST, progress=False)
    assert plain["text_phrasing"] == "describer"
    assert all(r["prompt_text"] == r["text"] for r in records(tmp_path / "describer"))
    assert "text_phrasing" not in json.loads((tmp_path / "describer" / "run.json").read_text())["options"]


def test_held_out_phrasings_refuse_texts_that_are_not_the_describers(described, text_model_dir, tmp_path):
    import pyarrow.parquet as pq

    shard = next(described.glob("test-*.parquet"))
    table = pq.read_table(shard)
    texts = ["a boss, in my words"] * table.num_rows
    column = table.schema.get_field_index("text")
    pq.write_table(table.set_column(column, table.schema.field(column), [texts]), shard)
    options = EvaluateOptions(limit=2, text_phrasing="heldout")
    with pytest.raises(CsgptError, match="is not the describer's") as info:
        evaluate(described, tmp_path / "x", [("model", text_model_dir)], options, progress=False)
    assert "csgpt annotate" in str(info.value)
    with pytest.raises(CsgptError, match="--text-phrasing"):
        EvaluateOptions(text_phrasing="poetry").check()


def test_the_command_takes_the_text_phrasing():
    import argparse

    from csgpt.cli import evaluate as command

    parser = argparse.ArgumentParser()
    command.add_parser(parser.add_subparsers())
    args = parser.parse_args(["evaluate", "--data", "d", "-o", "o", "--text-phrasing", "heldout"])
    assert args.text_phrasing == "heldout"
    assert parser.parse_args(["evaluate", "--data", "d", "-o", "o"]).text_phrasing == "describer"


def test_sources_keep_only_their_pairs_and_an_unknown_one_is_refused(data_dir):  # noqa: F811
    from csgpt.evaluate.run import select_rows

    every = select_rows(data_dir, EvaluateOptions())
    kinds = {row["source_kind"] for _, row in every}
    kind = sorted(kinds)[0]
    kept = select_rows(data_dir, EvaluateOptions(sources=[kind], limit=2))
    assert len(kept) == 2 and all(row["source_kind"] == kind for _, row in kept)
    with pytest.raises(CsgptError, match="no test pairs of nowhere; its sources are"):
        select_rows(data_dir, EvaluateOptions(sources=["nowhere"]))


def test_the_command_takes_sources():
    import argparse

    from csgpt.cli import evaluate as command

    parser = argparse.ArgumentParser()
    command.add_parser(parser.add_subparsers())
    args = parser.parse_args(["evaluate", "--data", "d", "-o", "o", "--source", "real", "--source", "synthetic"])
    assert args.sources == ["real", "synthetic"]
    assert parser.parse_args(["evaluate", "--data", "d", "-o", "o"]).sources is None


def test_a_run_of_some_sources_resumes(data_dir, model_dir, tmp_path):  # noqa: F811
    out = tmp_path / "report"
    options = EvaluateOptions(limit=1, num_candidates=1, max_new_tokens=16, sources=["parts"])
    evaluate(data_dir, out, [("model", model_dir)], options, progress=False)
    made = records(out)
    evaluate(data_dir, out, [("model", model_dir)], options, progress=False)  # its run.json holds the sources as a list
    assert records(out) == made
