import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from csgpt.convert.convert import ConvertOptions, convert_one
from csgpt.convert.runner import MANIFEST, convert_all, read_manifest, step_files
from csgpt.csg import Part, check_part
from csgpt.examples import EXAMPLES
from csgpt.script import read_script_file
from tests.helpers import needs_freecad

ALIGNED_EXAMPLES = ("boss_plate", "bracket", "flange", "stepped_shaft", "pillar_block")


@pytest.fixture(scope="module")
def example_steps(tmp_path_factory):
    """STEP files of parts the project makes, written by the CAD kernel."""
    pytest.importorskip("OCP")
    from csgpt.cad.export import write_step

    folder = tmp_path_factory.mktemp("steps")
    return {name: write_step(EXAMPLES[name]().cells, folder / f"{name}.step") for name in ALIGNED_EXAMPLES}


def test_examples_convert_and_verify(example_steps, tmp_path):
    needs_freecad()
    summary = convert_all(example_steps.values(), tmp_path, progress=False)
    assert summary.converted == len(example_steps) and not summary.rejected
    records = read_manifest(tmp_path)
    assert sorted(r["source"] for r in records) == sorted(str(p) for p in example_steps.values())
    for r in records:
        name = Path(r["source"]).stem
        converted = Part(read_script_file(r["output"]).cells)
        original = EXAMPLES[name]()
        assert sum(check_part(converted).volumes) == pytest.approx(sum(check_part(original).volumes), rel=1e-9)
        assert r["csg_volume"] == pytest.approx(r["cad_volume"], rel=1e-6)
        # GEOUNED splits the solid its own way, but the union covers the same points.
        points = np.random.default_rng(0).uniform(-50, 120, (20_000, 3))
        assert (converted.contains(points) == original.contains(points)).mean() > 0.9999


def test_rejections_carry_their_reason(example_steps, tmp_path):
    needs_freecad()
    garbage = tmp_path / "garbage.step"
    garbage.write_text("ISO-10303-21; not really")
    assert convert_one(garbage, tmp_path).reason == "unreadable"
    assert convert_one(tmp_path / "missing.step", tmp_path).reason == "unreadable"
    record = convert_one(example_steps["boss_plate"], tmp_path, ConvertOptions(min_cells=3))
    assert (record.reason, record.cells) == ("too_few_cells", 2)
    record = convert_one(example_steps["pillar_block"], tmp_path, ConvertOptions(max_cells=5))
    assert record.reason == "too_many_cells" and record.cells > 5
    assert not list(tmp_path.glob("*.py"))  # nothing written for a rejected file


def test_a_file_over_the_time_limit_is_a_timeout_and_the_run_goes_on(example_steps, tmp_path):
    needs_freecad()
    files = [example_steps["boss_plate"], example_steps["bracket"]]
    summary = convert_all(files, tmp_path, ConvertOptions(time_limit=0.05), workers=1, progress=False)
    assert summary.rejected == {"timeout": 2}
    assert {r["reason"] for r in read_manifest(tmp_path)} == {"timeout"}


def test_a_killed_run_resumes_without_loss_or_repeats(example_steps, tmp_path):
    needs_freecad()
    files = [str(p) for p in example_steps.values()] * 1
    command = [sys.executable, "-m", "csgpt", "convert", *files, "-o", str(tmp_path), "--workers", "1", "--no-progress"]
    process = subprocess.Popen(command, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(read_manifest(tmp_path)) < 2:
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    done_before = len(read_manifest(tmp_path))
    assert 2 <= done_before < len(files), "the run should be killed part way"
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    records = read_manifest(tmp_path)
    assert sorted(r["source"] for r in records) == sorted(files)
    assert all(r["status"] == "converted" for r in records)


def test_a_cut_manifest_line_is_dropped(tmp_path):
    record = {"source": "a.step", "part_id": "a", "status": "converted"}
    (tmp_path / MANIFEST).write_text(json.dumps(record) + "\n" + '{"source": "b.st')
    problems = []
    assert read_manifest(tmp_path, problems) == [record]
    assert problems == [f"{tmp_path / MANIFEST}:2: a last line cut short (a stopped run); dropped"]
    assert (tmp_path / MANIFEST).read_text() == json.dumps(record) + "\n"


def test_ray_executor_runs_the_same_function(example_steps, tmp_path):
    needs_freecad()
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        files = [example_steps["boss_plate"], example_steps["stepped_shaft"]]
        summary = convert_all(files, tmp_path, executor="ray", progress=False)
    finally:
        ray.shutdown()
    assert summary.converted == 2
    (tmp_path / "local").mkdir()
    local = convert_one(files[0], tmp_path / "local")
    ray_record = next(r for r in read_manifest(tmp_path) if r["source"] == str(files[0]))
    assert Path(ray_record["output"]).read_text() == Path(local.output).read_text()


def _records(*sources):
    return [{"source": s, "part_id": Path(s).stem, "status": "converted"} for s in sources]


def test_a_corrupt_line_inside_the_manifest_is_skipped_and_said_and_the_records_after_it_kept(tmp_path):
    first, second, third = _records("/p/a.step", "/p/b.step", "/p/c.step")
    text = json.dumps(first) + "\n" + '{"source": "/p/x.st\x00\x00 garbage\n' + "[1, 2]\n" + json.dumps(second) + "\n"
    text += json.dumps(third) + "\n"
    (tmp_path / MANIFEST).write_text(text)
    problems = []
    assert read_manifest(tmp_path, problems) == [first, second, third]
    assert problems == [
        f"{tmp_path / MANIFEST}:2: not JSON; line skipped",
        f"{tmp_path / MANIFEST}:3: not a record with source, part_id, status; line skipped",
    ]
    assert (tmp_path / MANIFEST).read_text() == text  # nothing is cut from the file
    with pytest.warns(UserWarning) as caught:  # a caller that asks for no list is warned
        assert len(read_manifest(tmp_path)) == 3
    assert [str(w.message) for w in caught] == problems


def test_a_whole_last_line_without_its_end_is_kept_and_ended(tmp_path):
    first, second = _records("/p/a.step", "/p/b.step")
    (tmp_path / MANIFEST).write_text(json.dumps(first) + "\n" + json.dumps(second))
    assert read_manifest(tmp_path) == [first, second]
    assert (tmp_path / MANIFEST).read_text() == json.dumps(first) + "\n" + json.dumps(second) + "\n"


def test_a_run_reports_the_manifest_lines_it_skipped(tmp_path, monkeypatch):
    step = tmp_path / "a.step"
    step.write_text("not a STEP file")
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / MANIFEST).write_text(json.dumps(_records(str(step))[0]) + "\n{oops\n")
    summary = convert_all([step], tmp_path / "parts", progress=False)
    assert summary.skipped == 1 and summary.converted == 0 and not summary.rejected
    assert summary.problems == (f"{tmp_path / 'parts' / MANIFEST}:2: not JSON; line skipped",)


def test_step_files_are_known_by_their_resolved_path(tmp_path, monkeypatch):
    folder = tmp_path / "steps"
    folder.mkdir()
    (folder / "a.step").write_text("x")
    (folder / "b.stp").write_text("x")
    (folder / "link.step").symlink_to(folder / "a.step")
    monkeypatch.chdir(tmp_path)
    found = step_files(["steps/a.step", "./steps/a.step", "steps/../steps/a.step", str(folder / "link.step"), "steps"])
    assert found == [(folder / "a.step").resolve(), (folder / "b.stp").resolve()]


def test_a_resumed_run_knows_a_file_by_another_spelling(tmp_path, monkeypatch):
    (tmp_path / "a.step").write_text("x")
    (tmp_path / "parts").mkdir()
    done = {"source": "a.step", "part_id": "a", "status": "rejected", "reason": "unreadable"}
    (tmp_path / "parts" / MANIFEST).write_text(json.dumps(done) + "\n")  # an earlier run, relative spelling
    monkeypatch.chdir(tmp_path)
    (tmp_path / "link.step").symlink_to(tmp_path / "a.step")
    for spelling in ("./a.step", "parts/../a.step", str(tmp_path / "a.step"), "link.step"):
        summary = convert_all([spelling], "parts", progress=False)
        assert summary.converted == 0 and not summary.rejected, spelling
    assert read_manifest(tmp_path / "parts") == [done]


def test_the_same_file_named_three_ways_is_converted_once(example_steps, tmp_path, monkeypatch):
    needs_freecad()
    step = example_steps["boss_plate"]
    link = tmp_path / "link.step"
    link.symlink_to(step)
    monkeypatch.chdir(step.parent)
    summary = convert_all([f"./{step.name}", f"../{step.parent.name}/{step.name}", link], tmp_path / "parts",
                          workers=1, progress=False)  # fmt: skip
    assert summary.converted == 1
    assert [r["source"] for r in read_manifest(tmp_path / "parts")] == [str(step.resolve())]
