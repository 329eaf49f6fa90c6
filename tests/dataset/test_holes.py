import json

import pytest

from csgpt.cad.checks import check_cells
from csgpt.cli import main
from csgpt.dataset.canonical import at_origin
from csgpt.dataset.edits import EDIT_COLUMNS, cell_key
from csgpt.dataset.holes import hole_edits, hole_rows, holes
from csgpt.examples import EXAMPLES
from csgpt.script import read_script
from csgpt.script.edits import read_edit_answer
from tests.helpers import write_parts_dir


def test_holes_and_pins_are_the_cylinders_kept_outside_or_inside_and_told_apart_by_their_place():
    bracket = at_origin(EXAMPLES["bracket"]().cells)
    assert [(type(s).__name__, word) for s, word in holes(bracket)] == [
        ("ZCylinder", "hole"),
        ("ZCylinder", "hole"),
        ("XCylinder", "hole"),
    ]
    assert [word for _, word in holes(at_origin(EXAMPLES["boss_plate"]().cells))] == ["pin"]  # the boss
    # A stepped shaft's three cylinders share one axis: an instruction could not say which, so none is offered.
    assert holes(at_origin(EXAMPLES["stepped_shaft"]().cells)) == []


def test_each_hole_is_made_wider_or_narrower_and_moved_and_every_result_is_sound():
    cells = at_origin(EXAMPLES["bracket"]().cells)
    volume = sum(check_cells(cells).volumes)
    edits = list(hole_edits(cells, "bracket"))
    assert [(kind, parameter) for kind, parameter, _, _ in edits] == [
        ("resize_hole", "S7.r"),
        ("move_hole", "S7.x0"),
        ("resize_hole", "S8.r"),
        ("move_hole", "S8.y0"),
        ("resize_hole", "S11.r"),
        ("move_hole", "S11.z0"),
    ]
    for kind, _, after, phrasings in edits:
        report = check_cells(after)
        assert report.cells_valid and report.overlap_free and report.connected
        if kind == "move_hole":
            assert abs(sum(report.volumes) - volume) < 1e-6 * volume  # a move keeps the material
        assert len(phrasings) == 3 and phrasings[0].startswith(("make the hole at (", "move the hole at ("))
    assert edits[1][3][0] == "move the hole at (x=20.0, y=20.0) 0.5 mm along +x"
    assert edits[1][3][2] == "move the hole at (x=20.0, y=20.0) to (x=20.5, y=20.0)"


def test_a_hole_edit_is_learnt_as_a_change_that_gives_the_part_after_it(tmp_path):
    parts = write_parts_dir(tmp_path / "parts", {"bracket": EXAMPLES["bracket"]().cells})
    built = hole_rows(parts, source="mine")
    (rows,) = [r for r in built.rows.values() if r]
    assert len(rows) == 6 and built.failed == []
    first = rows[0]
    assert set(first) == set(EDIT_COLUMNS) and first["family"] == "mine"
    assert first["output"] == "# change: S7\nS7 = openmc.ZCylinder(x0=20.0, y0=20.0, r=5.0 + 0.25)\n"
    for r in rows:
        answer = read_edit_answer(r["output"], read_script(r["input"]))
        assert sorted(map(cell_key, answer.cells)) == sorted(map(cell_key, read_script(r["after"]).cells))
        assert [f"C{i + 1}" for i in range(r["before_cells"]) if i not in answer.removed] == r["kept"]


def test_the_command_writes_hole_edits_and_says_what_gave_none(tmp_path, capsys):
    plain = EXAMPLES["boss_plate"]().cells[:1]  # the plate alone: no hole, no pin
    parts = write_parts_dir(tmp_path / "parts", {"bracket": EXAMPLES["bracket"]().cells, "block": plain})
    args = ["dataset", str(parts), "--holes", "--removals-per-part", "2", "-o", str(tmp_path / "data")]
    assert main(args) == 0
    assert "left out: no hole or pin 1 (holes.json says why)" in capsys.readouterr().out
    record = json.loads((tmp_path / "data" / "holes.json").read_text())
    assert sum(record["summary"]["rows"].values()) == 2
    assert record["summary"]["changes"] == record["summary"]["rows"]  # every hole edit is answered by a change
    assert record["failed"] == [
        {"edit_id": "block", "reason": "no hole or pin that can be made wider, narrower or moved"}
    ]
    with pytest.raises(SystemExit, match="give one of --edits, --removals and --holes"):
        main(["dataset", str(parts), "--holes", "--removals", "-o", str(tmp_path / "x")])
