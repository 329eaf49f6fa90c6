import json

from csgpt.annotate.describe import describe
from csgpt.cli import main
from csgpt.dataset.edits import EDIT_COLUMNS, kept_cells
from csgpt.dataset.removals import removal_rows
from csgpt.examples import EXAMPLES
from csgpt.script import read_script
from tests.helpers import write_parts_dir


def test_a_feature_cell_removed_keeps_every_other_cell(tmp_path):
    parts = write_parts_dir(tmp_path / "parts", {n: EXAMPLES[n]().cells for n in ("boss_plate", "stud_plate")})
    built = removal_rows(parts, describe)
    rows = {r["edit_id"]: r for split in built.rows.values() for r in split}
    assert built.failed == []
    assert sorted(rows) == ["boss_plate~remove-C2"] + [f"stud_plate~remove-C{i}" for i in range(2, 8)]
    words = "cylindrical boss on top"
    assert rows["boss_plate~remove-C2"]["instructions"] == [f"remove the {words}", f"take off the {words}",
                                                            f"delete the {words}"]  # fmt: skip
    studs = {r["instruction"] for k, r in rows.items() if k.startswith("stud_plate")}
    assert len(studs) == 6 and all(t.startswith("remove the cylindrical boss on top at (") for t in studs)
    for r in rows.values():
        assert set(r) == set(EDIT_COLUMNS)
        before, after = read_script(r["before"]).cells, read_script(r["after"]).cells
        assert len(after) == len(before) - 1 == len(r["kept"]) == r["after_cells"]
        pairs = kept_cells(before, after)
        assert [f"C{i + 1}" for i, _ in pairs] == r["kept"] and [f"C{j + 1}" for _, j in pairs] == r["kept_as"]
        assert r["parameter"] not in r["kept"]


def test_the_command_writes_removals_and_says_what_gave_none(tmp_path, capsys):
    block = EXAMPLES["boss_plate"]().cells[:1]
    parts = write_parts_dir(tmp_path / "parts", {"bracket": EXAMPLES["bracket"]().cells, "block": block})
    assert main(["dataset", str(parts), "--removals", "-o", str(tmp_path / "data")]) == 0
    assert "left out: nothing to remove 1" in capsys.readouterr().out
    record = json.loads((tmp_path / "data" / "removals.json").read_text())
    assert sum(record["summary"]["rows"].values()) == 1 and record["failed"][0]["edit_id"] == "block"
    assert sum(record["summary"]["changes"].values()) == 0  # a removal is no change


def test_removals_can_be_capped_per_part_and_large_parts_left_out(tmp_path):
    parts = write_parts_dir(tmp_path / "parts", {n: EXAMPLES[n]().cells for n in ("boss_plate", "stud_plate")})
    capped = removal_rows(parts, describe, per_part=2)
    ids = sorted(r["edit_id"] for split in capped.rows.values() for r in split)
    assert ids[0] == "boss_plate~remove-C2" and len(ids) == 3  # the stud plate's 6 studs: 2 of them
    assert capped.rows == removal_rows(parts, describe, per_part=2).rows  # the same 2 every time
    small = removal_rows(parts, describe, max_cells=3)
    assert [r["edit_id"] for split in small.rows.values() for r in split] == ["boss_plate~remove-C2"]
    assert [f["reason"] for f in small.failed] == ["more cells than 3: 7"]


def test_a_removal_is_learnt_as_its_remove_line_alone(tmp_path):
    parts = write_parts_dir(tmp_path / "parts", {"boss_plate": EXAMPLES["boss_plate"]().cells})
    (row,) = [r for split in removal_rows(parts, describe).rows.values() for r in split]
    assert row["output"] == "# remove: C2\n"
    assert row["input"].startswith("import openmc\n")
    assert row["input"].endswith("\n# edit: remove the cylindrical boss on top\n")
