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
from csgpt.convert.runner import MANIFEST, convert_all, read_manifest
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
    assert read_manifest(tmp_path) == [record]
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
