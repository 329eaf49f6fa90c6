import filecmp
import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from csgpt.cli import main
from csgpt.convert.convert import ConvertOptions
from csgpt.csg.aligned import bounding_box
from csgpt.dataset.edits import EDIT_COLUMNS, build_edit_rows, cell_key, kept_cells
from csgpt.script import read_script
from csgpt.script.edits import read_edit_answer
from tests.helpers import needs_freecad

BLOCK = """import openmc
S1 = openmc.XPlane(x0=0.0)
S2 = openmc.XPlane(x0=10.0)
S3 = openmc.YPlane(y0=0.0)
S4 = openmc.YPlane(y0=10.0)
S5 = openmc.ZPlane(z0=0.0)
S6 = openmc.ZPlane(z0={top})
C1 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)
S7 = openmc.ZCylinder(x0=5.0, y0=5.0, r={r})
S8 = openmc.ZPlane(z0=15.0)
C2 = openmc.Cell(region=-S7 & +S6 & -S8)
"""


def test_cells_are_kept_by_value_whatever_their_names_and_order():
    before = read_script(BLOCK.format(top=5.0, r=2.0)).cells
    assert kept_cells(before, before) == [(0, 0), (1, 1)]
    assert kept_cells(before, before[::-1]) == [(0, 1), (1, 0)]
    assert kept_cells(before, read_script(BLOCK.format(top=5.0, r=3.0)).cells) == [(0, 0)]  # the boss widened
    assert kept_cells(before, read_script(BLOCK.format(top=6.0, r=2.0)).cells) == []  # the plate thickened


PLATE = {"length": 80, "width": 40, "thickness": 10, "bosses": [
    {"x": 20, "y": 20, "d": 12, "h": 10, "bore_d": 0}, {"x": 60, "y": 20, "d": 20, "h": 10, "bore_d": 0}]}  # fmt: skip
KNOWN = [  # index, kind, parameter, new, before cells kept (measured: GEOUNED gives a plate cell and one per boss)
    (100, "thickness", "thickness", 12, []),
    (101, "boss_diameter", "bosses[1].d", 16, ["C1", "C2"]),
    (102, "remove_boss", "bosses[1]", None, ["C1", "C2"]),
]


@pytest.fixture(scope="module")
def converted(tmp_path_factory):
    """Three drawn triples, the known ones, one not made, one rejected and one not converted, all converted."""
    pytest.importorskip("OCP")
    needs_freecad()
    from csgpt.convert.runner import convert_all
    from csgpt.synth.edit_corpus import EDITS_MANIFEST, edit_names, write_triple
    from csgpt.synth.edits import Edit, apply_change, get_value

    tmp = tmp_path_factory.mktemp("edits")
    steps, again = tmp / "steps", tmp / "again"
    for folder in (steps, again):
        args = ["synth", "--edits", "-n", "3", "-o", str(folder), "--seed", "0", "--workers", "1", "--no-progress"]
        assert main(args) == 0
    records = [
        write_triple(
            Edit(
                "boss_plate",
                kind,
                path,
                get_value(PLATE, path),
                new,
                PLATE,
                apply_change(PLATE, path, new),
                (f"edit {path}",),
            ),
            index,
            steps,
        )  # fmt: skip
        for index, kind, path, new, _ in KNOWN
    ]
    records.append({"index": 103, "before": "edit-000103-before.step", "after": "edit-000103-after.step",
                    "status": "failed", "reason": "boss_plate: no part in 100 draws had an edit"})  # fmt: skip
    for index in (104, 105):  # 104: its after part times out; 105: never converted
        records.append(write_triple(Edit("boss_plate", "thickness", "thickness", 10, 8, PLATE,
                                         apply_change(PLATE, "thickness", 8), ("edit",)), index, steps))  # fmt: skip
    with (steps / EDITS_MANIFEST).open("a") as f:
        f.writelines(json.dumps(r) + "\n" for r in records)
    late = [steps / name for name in edit_names(104)[1:] + edit_names(105)]
    files = [p for p in sorted(steps.glob("*.step")) if p not in late]
    parts = tmp / "parts"
    assert convert_all(files, parts, workers=1, progress=False).converted == len(files)
    convert_all([late[0]], parts, ConvertOptions(time_limit=0.01), workers=1, progress=False)
    return steps, again, parts


def test_same_count_and_seed_give_the_same_files(converted):
    steps, again, _ = converted
    names = sorted(p.name for p in again.glob("*.step"))
    assert len(names) == 6
    assert all(filecmp.cmp(steps / n, again / n, shallow=False) for n in names)
    drawn = (steps / "edits.jsonl").read_text().splitlines()[:3]
    assert drawn == (again / "edits.jsonl").read_text().splitlines()


def test_rows_hold_both_parts_and_the_cells_kept(converted):
    steps, _, parts = converted
    built = build_edit_rows(parts, steps / "edits.jsonl")
    rows = {r["edit_id"]: r for split in built.rows.values() for r in split}
    assert sorted(rows) == ["edit-000000", "edit-000001", "edit-000002", "edit-000100", "edit-000101", "edit-000102"]
    for r in rows.values():
        assert set(r) == set(EDIT_COLUMNS)
        before, after = read_script(r["before"]).cells, read_script(r["after"]).cells
        assert (len(before), len(after)) == (r["before_cells"], r["after_cells"])
        assert bounding_box(before)[0] == [0.0, 0.0, 0.0]
        pairs = [(int(a[1:]) - 1, int(b[1:]) - 1) for a, b in zip(r["kept"], r["kept_as"])]
        assert kept_cells(before, after) == pairs  # the names still say it once the scripts are read back
        assert r["instruction"] == r["instructions"][0]
        answer = read_edit_answer(r["output"], read_script(r["input"]))  # what the model learns gives the after part
        assert sorted(map(cell_key, answer.cells)) == sorted(map(cell_key, after))
        assert [f"C{i + 1}" for i in answer.removed] == [c for c in (f"C{i + 1}" for i in range(len(before)))
                                                          if c not in r["kept"]]  # fmt: skip
    for index, kind, path, new, kept in KNOWN:
        r = rows[f"edit-{index:06d}"]
        assert (r["kind"], r["parameter"], json.loads(r["new"]), r["kept"]) == (kind, path, new, kept)
    # A thicker plate or a wider boss only moves surfaces, so it is answered by a change; a removal is not.
    assert rows["edit-000100"]["output"].startswith("# change: ")
    assert rows["edit-000101"]["output"].startswith("# change: ")
    assert rows["edit-000102"]["output"].startswith("# remove: C3\n")
    splits = {split for split, rs in built.rows.items() for r in rs if r["edit_id"] >= "edit-000100"}
    assert len(splits) == 1  # one before part, one split
    reasons = {f["edit_id"]: f["reason"] for f in built.failed}
    assert sorted(reasons) == ["edit-000103", "edit-000104", "edit-000105"]
    assert reasons["edit-000103"].startswith("not made")
    assert "edit-000104-after.step was rejected: timeout" in reasons["edit-000104"]
    assert "edit-000105-before.step is not in" in reasons["edit-000105"]


def test_the_dataset_command_writes_shards_and_what_it_left_out(converted, tmp_path, capsys):
    steps, _, parts = converted
    assert main(["dataset", str(parts), "--edits", str(steps / "edits.jsonl"), "-o", str(tmp_path)]) == 0
    assert "left out: not converted yet 1, not made 1, was rejected 1" in capsys.readouterr().out
    record = json.loads((tmp_path / "edits.json").read_text())
    table = [r for s in record["shards"].values() for name in s for r in pq.read_table(tmp_path / name).to_pylist()]
    assert len({r["edit_id"] for r in table}) == sum(record["summary"]["rows"].values()) == 6
    train = pq.read_table(tmp_path / "train-edits.parquet").to_pylist()
    for edit_id in {r["edit_id"] for r in train}:  # a train row per phrasing, each prompted with its own
        rows = [r for r in train if r["edit_id"] == edit_id]
        assert [r["instruction"] for r in rows] == rows[0]["instructions"]
        assert all(r["input"].endswith(f"\n# edit: {r['instruction']}\n") for r in rows)
    assert len(record["failed"]) == 3
    assert record["summary"]["kept"]["boss_plate/boss_diameter"] == {
        "before_cells": 3, "kept": 2, "triples_keeping_some": 1}  # fmt: skip
    assert all(Path(tmp_path, n).exists() for s in record["shards"].values() for n in s)
