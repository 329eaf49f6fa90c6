"""``csgpt annotate`` over a dataset folder: new shards in place, resume, cache, failures, stops."""

import json

import pytest

from csgpt.annotate import annotate as annotate_module
from csgpt.annotate.annotate import AnnotateOptions, annotate_dataset, annotate_row
from csgpt.annotate.vlm import VlmOptions
from csgpt.errors import CsgptError
from csgpt.examples import EXAMPLES
from csgpt.render.views import RenderOptions
from tests.annotate.server import FakeEndpoint
from tests.helpers import write_parts_dir

pq = pytest.importorskip("pyarrow.parquet")

from csgpt.dataset.build import DatasetOptions, build_dataset, iter_rows  # noqa: E402

TINY = RenderOptions(size=32, supersample=1)
FAST = {"backoff": 0.001, "max_backoff": 0.01, "timeout": 5.0, "workers": 2}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("annotate")
    names = ("boss_plate", "bracket", "flange", "stepped_shaft", "manifold")
    parts = write_parts_dir(folder / "parts", {n: EXAMPLES[n]().cells for n in names})
    build_dataset(parts, folder / "data", DatasetOptions(variant="cut", test_percent=30, workers=1), progress=False)
    return folder / "data"


@pytest.fixture
def data(built, tmp_path):
    copy = tmp_path / "data"
    copy.mkdir()
    for f in built.iterdir():
        if f.is_file():
            (copy / f.name).write_bytes(f.read_bytes())
    return copy


def rows(folder):
    return [*iter_rows(folder, "train"), *iter_rows(folder, "test")]


def shard_state(folder):
    return {p.name: (pq.read_schema(p), pq.read_metadata(p).num_rows) for p in sorted(folder.glob("*.parquet"))}


def vlm(endpoint, **options):
    return AnnotateOptions(
        annotator="vlm", render=TINY, vlm=VlmOptions(base_url=endpoint.base_url, **{**FAST, **options})
    )


def test_describe_fills_every_row_in_place(data):
    before = shard_state(data)
    manifest = (data / "dataset.json").read_bytes()
    report = annotate_dataset(data, progress=False)
    after = rows(data)
    assert report.annotated == len(after) > 0 and report.failed == 0 and report.skipped == 0
    assert shard_state(data) == before and (data / "dataset.json").read_bytes() == manifest
    assert not list(data.glob(".*.tmp"))
    for row in after:
        assert row["text"] == annotate_row(row) and "\n" not in row["text"]
    again = annotate_dataset(data, progress=False)
    assert again.annotated == 0 and again.skipped == len(after) and again.shards == 0


def test_describe_in_worker_processes_gives_the_same_notes(data, tmp_path):
    annotate_dataset(data, AnnotateOptions(workers=2), progress=False)
    assert all(row["text"] == annotate_row(row) for row in rows(data))


def test_limit_then_resume(data):
    first = annotate_dataset(data, AnnotateOptions(limit=3), progress=False)
    assert first.annotated == 3 and sum(bool(r["text"]) for r in rows(data)) == 3
    second = annotate_dataset(data, progress=False)
    assert second.skipped == 3 and second.annotated == len(rows(data)) - 3


def test_an_unreadable_row_fails_alone(data):
    shard = sorted(data.glob("train-*.parquet"))[0]
    table = pq.read_table(shard)
    inputs = table.column("input").to_pylist()
    inputs[0] = "import os\n"
    table = table.set_column(table.schema.get_field_index("input"), "input", [inputs])
    pq.write_table(table, shard)
    report = annotate_dataset(data, progress=False)
    assert report.failed == 1 and report.annotated == len(rows(data)) - 1
    ((where, reason),) = report.failures
    assert where.startswith(f"{shard.name}:0 ") and "input:1:1" in reason
    assert pq.read_table(shard).column("text").to_pylist()[0] == ""


def test_vlm_annotates_caches_and_costs_nothing_again(data):
    with FakeEndpoint() as endpoint:
        report = annotate_dataset(data, vlm(endpoint), progress=False)
        texts = [r["text"] for r in rows(data)]
        assert report.annotated == len(texts) and report.cached == 0 and report.failed == 0
        assert all(t.startswith("note ") for t in texts) and not endpoint.problems
        asked = endpoint.requests
        again = annotate_dataset(data, vlm(endpoint), progress=False)
        assert again.skipped == len(texts) and endpoint.requests == asked
        overwrite = annotate_dataset(
            data, AnnotateOptions(annotator="vlm", overwrite=True, render=TINY, vlm=vlm(endpoint).vlm), progress=False
        )
        assert overwrite.cached == len(texts) and endpoint.requests == asked
    assert [r["text"] for r in rows(data)] == texts


def test_vlm_retries_and_leaves_failures_without_text(data):
    with FakeEndpoint() as endpoint:
        endpoint.fail_first = 1
        seen: dict[bytes, int] = {}
        endpoint.refuse = lambda image: seen.setdefault(image, len(seen)) % 2 == 1  # every other picture, always
        report = annotate_dataset(data, vlm(endpoint, give_up_after=1000), progress=False)
    texts = [r["text"] for r in rows(data)]
    assert report.failed == texts.count("") > 0 and report.annotated == len(texts) - report.failed > 0
    assert all(reason.startswith("HTTP 400") for _, reason in report.failures)
    assert all(t == "" or t.startswith("note ") for t in texts)


def test_garbage_is_never_taken_as_a_note(data):
    with FakeEndpoint() as endpoint:
        endpoint.garbage = True
        report = annotate_dataset(data, vlm(endpoint, retries=1, give_up_after=1000), progress=False)
    assert report.annotated == 0 and report.failed == len(rows(data)) and report.shards == 0
    assert all(r["text"] == "" for r in rows(data)) and not list((data / ".annotate-cache").rglob("*.json"))


def test_a_refusing_endpoint_stops_the_run_and_keeps_what_was_done(data):
    with FakeEndpoint() as endpoint:
        done = annotate_dataset(
            data, AnnotateOptions(annotator="vlm", limit=4, render=TINY, vlm=vlm(endpoint).vlm), progress=False
        )
        assert done.annotated == 4
        endpoint.status = 401
        stopped = annotate_dataset(data, vlm(endpoint), progress=False)
        assert stopped.stopped and "401" in stopped.stopped and stopped.annotated == 0
        assert sum(bool(r["text"]) for r in rows(data)) == 4
        endpoint.status = None
        rest = annotate_dataset(data, vlm(endpoint), progress=False)
    assert rest.skipped == 4 and all(r["text"] for r in rows(data))


def test_a_stop_mid_shard_writes_what_it_has(data, monkeypatch):
    calls = []
    real = annotate_module._describe

    def interrupted(row, **phrasings):
        if len(calls) == 3:
            raise KeyboardInterrupt
        calls.append(row)
        return real(row, **phrasings)

    monkeypatch.setattr(annotate_module, "_describe", interrupted)
    with pytest.raises(KeyboardInterrupt):
        annotate_dataset(data, progress=False)
    assert sum(bool(r["text"]) for r in rows(data)) == 3


def test_the_command(data, monkeypatch, capsys):
    from csgpt import cli
    from csgpt.cli import annotate as annotate_command

    if annotate_command not in cli.COMMANDS:
        monkeypatch.setattr(cli, "COMMANDS", (*cli.COMMANDS, annotate_command))
    assert cli.main(["annotate", str(data), "--no-progress", "--splits", "test"]) == 0
    out = capsys.readouterr().out
    assert "failed 0" in out and all(r["text"] for r in iter_rows(data, "test"))
    with FakeEndpoint() as endpoint:
        endpoint.status = 403
        argv = ["annotate", str(data), "--annotator", "vlm", "--base-url", endpoint.base_url, "--no-progress"]
        assert cli.main(argv) == 2
    assert "stopped early" in capsys.readouterr().err
    assert cli.main(["annotate", str(data / "nothing"), "--no-progress"]) == 2
    assert "no train/test shards" in capsys.readouterr().err
    assert json.loads((data / "dataset.json").read_text())["shards"]


def test_a_stop_drops_the_requests_not_begun(data, monkeypatch):
    calls = []
    real = annotate_module._Vlm.__call__

    def interrupted(self, row):
        calls.append(row)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(self, row)

    monkeypatch.setattr(annotate_module._Vlm, "__call__", interrupted)
    with FakeEndpoint() as endpoint, pytest.raises(KeyboardInterrupt):
        annotate_dataset(data, vlm(endpoint, workers=1), progress=False)
    total = len(rows(data))
    assert 3 <= len(calls) <= 4 < total  # the one worker may have begun one more row
    assert 2 <= sum(bool(r["text"]) for r in rows(data)) < total


def test_training_phrasings_rewrite_the_train_split_only(data):
    report = annotate_dataset(data, AnnotateOptions(phrasings="train"), progress=False)
    assert report.failed == 0 and report.annotated == len(rows(data))
    train, test = list(iter_rows(data, "train")), list(iter_rows(data, "test"))
    assert all(r["text"] == annotate_row(r, "train") for r in train)
    assert any(r["text"] != annotate_row(r) for r in train)
    assert all(r["text"] == annotate_row(r) for r in test)  # evaluation's reference stays the describer's
    again = annotate_dataset(data, AnnotateOptions(phrasings="train", overwrite=True, workers=2), progress=False)
    assert again.annotated == report.annotated and [r["text"] for r in iter_rows(data, "train")] == [
        r["text"] for r in train
    ]


def test_phrasings_need_the_describer():
    with pytest.raises(CsgptError, match="--annotator describe"):
        AnnotateOptions(annotator="vlm", phrasings="train").check()
    with pytest.raises(CsgptError, match="phrasings must be one of"):
        AnnotateOptions(phrasings="heldout").check()


def test_the_command_takes_phrasings(data, monkeypatch, capsys):
    from csgpt import cli
    from csgpt.cli import annotate as annotate_command

    if annotate_command not in cli.COMMANDS:
        monkeypatch.setattr(cli, "COMMANDS", (*cli.COMMANDS, annotate_command))
    assert cli.main(["annotate", str(data), "--no-progress", "--phrasings", "train"]) == 0
    assert all(r["text"] == annotate_row(r, "train") for r in iter_rows(data, "train"))
