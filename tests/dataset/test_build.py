import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from csgpt.csg import check_part
from csgpt.csg.aligned import bounding_box
from csgpt.csg.transform import AXIS_SYMMETRIES, map_cells
from csgpt.dataset.build import DatasetOptions, build_dataset, in_test_split, iter_rows
from csgpt.dataset.canonical import signature
from csgpt.examples import EXAMPLES
from csgpt.script import read_completion, read_script
from tests.helpers import write_parts_dir

pytest.importorskip("pyarrow")


def stretched(cells, factor):
    """A different part: the cells stretched along x."""
    from csgpt.csg.surfaces import XPlane

    out = []
    for c in cells:
        halfspaces = []
        for h in c.halfspaces:
            s = h.surface
            halfspaces.append(type(h)(XPlane(s.x0 * factor), h.sense) if isinstance(s, XPlane) else h)
        out.append(type(c)(tuple(halfspaces)))
    return tuple(out)


@pytest.fixture
def parts_dir(tmp_path):
    parts = {name: build().cells for name, build in EXAMPLES.items()}
    # Copies that are the same shape moved, scaled, turned or mirrored: all duplicates.
    parts["zz-copy-1"] = map_cells(parts["pillar_block"], AXIS_SYMMETRIES[13], shift=(3, 4, 5), scale=2.5)
    parts["zz-copy-2"] = map_cells(parts["bracket"], AXIS_SYMMETRIES[40], shift=(-7, 0, 1))
    return write_parts_dir(tmp_path / "parts", parts)


def test_duplicates_under_moves_scales_and_symmetries():
    cells = EXAMPLES["manifold"]().cells
    for symmetry in AXIS_SYMMETRIES:
        assert signature(map_cells(cells, symmetry, shift=(1.5, -2, 7), scale=3.0)) == signature(cells)
    assert signature(stretched(cells, 1.1)) != signature(cells)


def test_pairs_are_valid_connected_splits(parts_dir, tmp_path):
    out = tmp_path / "data"
    summary = build_dataset(parts_dir, out, DatasetOptions(variant="cut_order", max_orderings=6), progress=False)
    assert summary.parts == len(EXAMPLES) and summary.duplicates == 2
    rows = [*iter_rows(out, "train"), *iter_rows(out, "test")]
    assert sum(summary.rows.values()) == len(rows) > 0
    for row in rows:
        script = read_script(row["input"])
        completion = read_completion(row["output"], script)
        assert len(script.cells) == row["input_cells"] and len(completion.cells) == row["output_cells"]
        assert check_part(script.cells + completion.cells).valid
        assert check_part(script.cells).connected  # every prefix of a connected ordering is connected
        used = {s for c in completion.cells for s in c.surfaces}
        assert [n for n, s in script.names.items() if s in used and s in set(script.reuse)] == row["reuse"]
        assert row["text"] == ""
    for row in rows:  # every part is moved so that its bounding box starts at the origin
        whole = read_script(row["input"] + row["output"])
        assert bounding_box(whole.cells)[0] == [0.0, 0.0, 0.0]


@pytest.mark.parametrize(("variant", "per_part"), [("none", lambda n: 1), ("cut", lambda n: n - 1)])
def test_variants_without_orderings(parts_dir, tmp_path, variant, per_part):
    out = tmp_path / variant
    build_dataset(parts_dir, out, DatasetOptions(variant=variant), progress=False)
    rows = [*iter_rows(out, "train"), *iter_rows(out, "test")]
    counts = {}
    for row in rows:
        counts[row["part_id"]] = counts.get(row["part_id"], 0) + 1
    for name, build in EXAMPLES.items():
        assert counts[name] == per_part(len(build().cells))


def test_same_inputs_same_bytes_and_resume(parts_dir, tmp_path):
    options = DatasetOptions(variant="order", max_orderings=5, seed=3)
    build_dataset(parts_dir, tmp_path / "a", options, progress=False)
    build_dataset(parts_dir, tmp_path / "b", options, progress=False)
    names = sorted(p.name for p in (tmp_path / "a").iterdir() if p.is_file())
    assert names == sorted(p.name for p in (tmp_path / "b").iterdir() if p.is_file())
    for name in names:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    # Lose half of the per-part work, as a killed run would, and build again.
    for work in sorted((tmp_path / "a" / ".work").iterdir())[::2]:
        work.unlink()
    build_dataset(parts_dir, tmp_path / "a", options, progress=False)
    for name in names:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name


def test_split_is_stable_when_parts_are_added(tmp_path):
    ids = [f"part-{i}" for i in range(2000)]
    assert 150 < sum(in_test_split(i, 10) for i in ids) < 250  # about the share asked for
    base = EXAMPLES["pillar_block"]().cells
    parts = {f"p{i:03d}": stretched(base, 1 + i / 100) for i in range(40)}
    build_dataset(write_parts_dir(tmp_path / "few", dict(list(parts.items())[:20])), tmp_path / "a",
                  DatasetOptions(variant="none", test_percent=30), progress=False)  # fmt: skip
    build_dataset(write_parts_dir(tmp_path / "all", parts), tmp_path / "b",
                  DatasetOptions(variant="none", test_percent=30), progress=False)  # fmt: skip

    def splits(folder):
        return {p["part_id"]: p["split"] for p in json.loads((folder / "dataset.json").read_text())["parts"]}

    before, after = splits(tmp_path / "a"), splits(tmp_path / "b")
    assert {"train", "test"} == set(before.values())
    assert {k: after[k] for k in before} == before


def test_a_killed_build_resumes(tmp_path):
    base = EXAMPLES["pillar_block"]().cells
    parts = {f"p{i:03d}": stretched(base, 1 + i / 100) for i in range(60)}
    parts_dir = write_parts_dir(tmp_path / "parts", parts)
    out = tmp_path / "data"
    command = [sys.executable, "-m", "csgpt", "dataset", str(parts_dir), "-o", str(out), "--workers", "1",
               "--no-progress", "--variant", "cut_order", "--max-orderings", "8"]  # fmt: skip
    process = subprocess.Popen(command, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list((out / ".work").glob("*.json"))) < 10:
        time.sleep(0.02)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    assert 10 <= len(list((out / ".work").glob("*.json"))) < 60, "the build should be killed part way"
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    reference = tmp_path / "reference"
    build_dataset(parts_dir, reference, DatasetOptions(variant="cut_order", max_orderings=8, workers=1), progress=False)
    for shard in sorted(reference.glob("*.parquet")):
        assert (out / shard.name).read_bytes() == shard.read_bytes()


def test_loads_with_datasets(parts_dir, tmp_path):
    datasets = pytest.importorskip("datasets")
    out = tmp_path / "data"
    summary = build_dataset(parts_dir, out, DatasetOptions(variant="cut", test_percent=30), progress=False)
    loaded = datasets.load_dataset("parquet", data_dir=str(out), cache_dir=str(tmp_path / "cache"))
    assert {k: len(v) for k, v in loaded.items()} == summary.rows
    assert set(loaded["train"].column_names) >= {"part_id", "input", "output", "reuse", "input_cells", "output_cells",
                                                 "variant", "text"}  # fmt: skip
    assert (out / "parts_by_cells.png").stat().st_size > 1000
    assert Path(out / "dataset.json").exists()
    assert np.isin(list(summary.cell_counts), [len(b().cells) for b in EXAMPLES.values()]).all()


def test_bad_parts_are_skipped_with_their_reason_and_the_build_goes_on(tmp_path):
    from csgpt.csg import Cell, Halfspace, XPlane, YPlane, ZPlane

    good = {name: EXAMPLES[name]().cells for name in ("boss_plate", "bracket")}
    box = EXAMPLES["boss_plate"]().cells[0]
    folder = write_parts_dir(tmp_path / "parts", {"a-far": good["boss_plate"], **good, "c-twice": (box, box)})
    far = (folder / "a-far.py").read_text().replace("x0=0.0", "x0=-2000000.0", 1)  # a part 2 km long
    (folder / "a-far.py").write_text(far)
    open_cell = Cell((Halfspace(XPlane(0.0), 1), Halfspace(YPlane(0.0), 1), Halfspace(ZPlane(0.0), 1)))
    write_parts_dir(tmp_path / "more", {"d-open": (open_cell, box)})
    (folder / "d-open.py").write_text((tmp_path / "more" / "d-open.py").read_text())
    lines = (folder / "manifest.jsonl").read_text().splitlines()
    lines[1:1] = ['{"source": "x.step", "part_id": "x", "st', json.dumps({"source": "e.step", "part_id": "e-missing",
                  "status": "converted"}), json.dumps({"source": "d.step", "part_id": "d-open", "status": "converted"}),
                  json.dumps({"source": "f.step", "part_id": "../../f", "status": "converted"})]  # fmt: skip
    (folder / "manifest.jsonl").write_text("\n".join(lines) + "\n")

    out = tmp_path / "data"
    summary = build_dataset(folder, out, DatasetOptions(variant="cut", workers=1), progress=False)
    assert summary.parts == 2 and summary.skipped == 6
    manifest = json.loads((out / "dataset.json").read_text())
    assert sorted(p["part_id"] for p in manifest["parts"]) == ["boss_plate", "bracket"]
    reasons = {s["part_id"]: s["reason"] for s in manifest["skipped"]}
    assert reasons[None] == f"{folder / 'manifest.jsonl'}:2: not JSON; line skipped"
    assert "a-far.py:2:" in reasons["a-far"] and "is out of range" in reasons["a-far"]
    assert "e-missing.py" in reasons["e-missing"] and "cannot read the script" in reasons["e-missing"]
    assert reasons["../../f"].endswith("part id '../../f' is not a file name")
    assert reasons["c-twice"] == "cells C1 and C2 overlap by 8000 mm^3"
    assert reasons["d-open"] == "cell C1 is unbounded or empty"
    rows = [*iter_rows(out, "train"), *iter_rows(out, "test")]
    assert {r["part_id"] for r in rows} == {"boss_plate", "bracket"}
