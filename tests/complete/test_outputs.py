import json

import pytest

from csgpt.complete import Candidate, Completion, judge, write_outputs
from csgpt.complete.complete import read_input
from csgpt.csg.volume import cell_volume
from csgpt.errors import CsgptError
from csgpt.examples import EXAMPLES
from csgpt.script import read_script, read_script_file
from csgpt.script.writer import write_pair
from tests.helpers import needs_freecad


def result_of(text_of_completion=None) -> Completion:
    """A completion result around the true completion of the boss plate (judged by the real checks)."""
    cells = EXAMPLES["boss_plate"]().cells
    source, output = write_pair(cells[:1], cells[1:])
    script = read_script(source)
    text = text_of_completion or output
    candidate = Candidate(text, -12.5, 40, judge(text, script, script.reuse))
    best = candidate if candidate.passed else None
    return Completion(script, source, script.reuse, None, (candidate,), best, 0.1, {"seed": 0})


def test_outputs_are_whole_and_read_back(tmp_path):
    pytest.importorskip("OCP")
    written = write_outputs(result_of(), tmp_path / "out")
    assert sorted(written) == ["completion.py", "input.py", "part.png", "part.py", "part.step", "report.json"]
    part = read_script_file(written["part.py"])
    assert part.cells == EXAMPLES["boss_plate"]().cells
    assert written["part.png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = json.loads(written["report.json"].read_text())
    assert report["passed"] and report["best"] == 0 and report["candidates"][0]["checks"]["reuse_used"]
    assert report["note"] == "cylindrical boss on top"  # the boss plate's boss, in the describer's words
    assert not [p for p in (tmp_path / "out").iterdir() if p.name.startswith(".")]  # no staging left


def test_nothing_is_written_without_a_passing_candidate(tmp_path):
    result = result_of("C2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)\n")
    assert result.best is None and "overlapping" in result.why_none() and result.note is None
    with pytest.raises(CsgptError, match="none of the 1 candidates"):
        write_outputs(result, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_a_step_input_is_converted_and_moved_to_the_origin(tmp_path):
    needs_freecad()
    from csgpt.cad.export import write_step
    from csgpt.csg.transform import map_cells

    cells = map_cells(EXAMPLES["boss_plate"]().cells, shift=[5.0, -3.0, 2.0])
    step = write_step(cells, tmp_path / "boss_plate.step")
    script = read_input(step)
    total = sum(cell_volume(c) for c in script.cells)
    assert total == pytest.approx(sum(cell_volume(c) for c in cells), rel=1e-6)
    lo = [min(h.surface.x0 for c in script.cells for h in c.halfspaces if type(h.surface).__name__ == "XPlane")]
    assert lo == [0.0]


def test_a_step_that_does_not_convert_is_refused(tmp_path):
    needs_freecad()
    bad = tmp_path / "bad.step"
    bad.write_text("ISO-10303-21;\nnot a step file\n")
    with pytest.raises(CsgptError, match="did not convert"):
        read_input(bad)
