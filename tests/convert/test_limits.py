"""Parts the script format cannot hold: refused at once, or when their script does not read back."""

import json
import re
import time

import pytest

from csgpt.convert import convert as convert_module
from csgpt.convert.convert import MIN_SIZE, PART_LIMITS, REASONS, ConvertOptions, convert_one
from csgpt.examples import EXAMPLES
from csgpt.script import read_script_file


@pytest.fixture(scope="module")
def boss_step(tmp_path_factory):
    """A STEP file of a part the project makes (40 x 20 x 25 mm), written by the CAD kernel in mm."""
    pytest.importorskip("OCP")
    from csgpt.cad.export import write_step

    step = write_step(EXAMPLES["boss_plate"]().cells, tmp_path_factory.mktemp("steps") / "boss.step")
    assert "SI_UNIT(.MILLI.,.METRE.)" in step.read_text()
    return step


def _with_unit(step, folder, prefix):
    """The same STEP file with its length unit changed (``$`` for the plain metre)."""
    out = folder / f"boss-{prefix.strip('.$') or 'metre'}.step"
    out.write_text(step.read_text().replace("SI_UNIT(.MILLI.,.METRE.)", f"SI_UNIT({prefix},.METRE.)"))
    return out


@pytest.mark.parametrize(
    ("prefix", "why"),
    [
        (".KILO.", r"reaches 4e\+07 mm from the origin, past the script format's 1e\+06 mm"),  # 40 km
        (".MICRO.", r"is 0.04 mm across, less than 0.1 mm"),  # 40 micrometres
    ],
)
def test_a_part_of_an_absurd_unit_is_refused_at_once(boss_step, tmp_path, prefix, why):
    step = _with_unit(boss_step, tmp_path, prefix)
    start = time.perf_counter()
    record = convert_one(step, tmp_path)
    assert (record.status, record.reason) == ("rejected", "out_of_range")
    assert record.detail.startswith("the part ") and "check the STEP file's length unit" in record.detail
    assert re.search(why, record.detail), record.detail
    assert record.geouned_seconds == 0.0 and time.perf_counter() - start < 10  # GEOUNED never ran
    assert not list(tmp_path.glob("*.py"))


def test_a_metre_unit_within_the_range_is_not_refused_for_its_size(boss_step, tmp_path):
    record = convert_one(_with_unit(boss_step, tmp_path, "$"), tmp_path)  # 40 m: large, and within the range
    assert record.reason != "out_of_range" and record.cad_volume == pytest.approx(9.69646e12, rel=1e-5)


def test_the_limits_are_named_among_the_reasons():
    assert {"out_of_range", "reader_refused"} <= set(REASONS)
    assert PART_LIMITS.max_abs_number == 1e6 and MIN_SIZE > 0
    assert ConvertOptions(max_cells=PART_LIMITS.max_cells + 1).problems() == [
        f"max_cells must be at most {PART_LIMITS.max_cells}, the most cells a part file may hold"
    ]
    assert ConvertOptions(surfaces="cones").problems() == ["surfaces must be one of aligned, planes, not 'cones'"]


# What GEOUNED might write for a 10 mm cube (cm): its cell closed by a cylinder of 12 km
# around it, which the cube's volume does not notice and the script reader refuses.
HUGE_CYLINDER = """import openmc
S1 = openmc.XPlane(x0=0.0)
S2 = openmc.XPlane(x0=1.0)
S3 = openmc.YPlane(y0=0.0)
S4 = openmc.YPlane(y0=1.0)
S5 = openmc.ZPlane(z0=0.0)
S6 = openmc.ZPlane(z0=0.5)
S7 = openmc.ZPlane(z0=1.0)
S8 = openmc.ZCylinder(x0=0.0, y0=0.0, r=120000.0)
C1 = openmc.Cell(region=((+S1 & -S2 & +S3 & -S4 & +S5 & -S6 & -S8) | (+S1 & -S2 & +S3 & -S4 & +S6 & -S7)))
"""


@pytest.fixture
def cube_step(tmp_path):
    pytest.importorskip("OCP")
    from csgpt.cad.export import write_step
    from csgpt.csg import Cell, Halfspace, XPlane, YPlane, ZPlane

    cube = Cell(tuple(Halfspace(p(v), s) for p in (XPlane, YPlane, ZPlane) for v, s in ((0.0, 1), (10.0, -1))))
    return write_step([cube], tmp_path / "cube.step")


def test_a_part_whose_script_the_reader_refuses_is_rejected_and_not_written(cube_step, tmp_path, monkeypatch):
    monkeypatch.setattr(convert_module, "run_geouned", lambda source, settings: HUGE_CYLINDER)
    record = convert_one(cube_step, tmp_path / "out")
    assert (record.status, record.reason, record.cells) == ("rejected", "reader_refused", 2)
    assert "does not read back" in record.detail and "ZCylinder r = 1200000.0 is out of range" in record.detail
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())
    json.dumps(record.to_json())  # the manifest line it becomes


def test_a_part_that_reads_back_is_written_as_verified(cube_step, tmp_path, monkeypatch):
    monkeypatch.setattr(
        convert_module, "run_geouned", lambda source, settings: HUGE_CYLINDER.replace("120000.0", "20.0")
    )
    (tmp_path / "out").mkdir()
    record = convert_one(cube_step, tmp_path / "out")
    assert record.status == "converted", record
    cells = read_script_file(record.output, PART_LIMITS).cells
    assert len(cells) == 2 and record.csg_volume == pytest.approx(1000.0)
