"""The surface filter: ``aligned`` (the paper's, the default) and ``planes`` (tilted planes too)."""

import math

import numpy as np
import pytest

from csgpt.convert.convert import ConvertOptions, convert_one
from csgpt.convert.runner import convert_all, read_manifest
from csgpt.convert.step_file import read_step, unsupported_faces
from csgpt.csg import Cell, Halfspace, Part, XPlane, YPlane, ZCylinder, ZPlane
from csgpt.csg.surfaces import Plane
from csgpt.csg.volume import cell_volume
from csgpt.errors import CsgptError
from csgpt.script import Limits, read_script_file
from tests.helpers import needs_freecad, shared_data

PLANES = ConvertOptions(surfaces="planes")

# A block of 40 x 20 x 10 mm with its top edge at x = 40 chamfered at 45 degrees (x + z <= 45),
# and a boss on top: a part the project makes, with one tilted face.
_SQRT_HALF = math.sqrt(0.5)
CHAMFERED = (
    Cell(
        (
            Halfspace(XPlane(0.0), 1),
            Halfspace(XPlane(40.0), -1),
            Halfspace(YPlane(0.0), 1),
            Halfspace(YPlane(20.0), -1),
            Halfspace(ZPlane(0.0), 1),
            Halfspace(ZPlane(10.0), -1),
            Halfspace(Plane(_SQRT_HALF, 0.0, _SQRT_HALF, 45.0 * _SQRT_HALF), -1),
        )
    ),
    Cell((Halfspace(ZCylinder(15.0, 10.0, 5.0), -1), Halfspace(ZPlane(10.0), 1), Halfspace(ZPlane(18.0), -1))),
)
CHAMFERED_VOLUME = 40 * 20 * 10 - 0.5 * 5 * 5 * 20 + math.pi * 25 * 8


def _write(shape, path):
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.Interface import Interface_Static
    from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer

    writer = STEPControl_Writer()
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    writer.Transfer(shape, STEPControl_AsIs)
    assert writer.Write(str(path)) == IFSelect_RetDone
    return path


@pytest.fixture(scope="module")
def steps(tmp_path_factory):
    """STEP files made here: the chamfered block, and blocks with a tilted hole and with a cone."""
    pytest.importorskip("OCP")
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut, BRepAlgoAPI_Fuse
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCone, BRepPrimAPI_MakeCylinder
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt

    from csgpt.cad.export import write_step

    folder = tmp_path_factory.mktemp("steps")
    block = BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), 40.0, 20.0, 10.0).Shape()
    tilted = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(20, 10, -5), gp_Dir(0.3, 0.0, 1.0)), 3.0, 30.0).Shape()
    cone = BRepPrimAPI_MakeCone(gp_Ax2(gp_Pnt(20, 10, 10), gp_Dir(0, 0, 1)), 6.0, 2.0, 8.0).Shape()
    return {
        "chamfered": write_step(CHAMFERED, folder / "chamfered.step"),
        "tilted_hole": _write(BRepAlgoAPI_Cut(block, tilted).Shape(), folder / "tilted_hole.step"),
        "cone": _write(BRepAlgoAPI_Fuse(block, cone).Shape(), folder / "cone.step"),
    }


def test_the_default_filter_is_the_papers_and_rejects_a_tilted_plane(steps, tmp_path):
    assert ConvertOptions().surfaces == "aligned"
    record = convert_one(steps["chamfered"], tmp_path)
    assert (record.reason, record.detail) == ("unsupported_surface", "tilted plane")
    assert record.faces["tilted plane"] == 1


@pytest.mark.parametrize(("name", "kinds"), [("tilted_hole", ["tilted cylinder"]), ("cone", ["cone"])])
def test_the_planes_filter_still_rejects_other_surfaces_with_their_kind(steps, tmp_path, name, kinds):
    record = convert_one(steps[name], tmp_path, PLANES)
    assert (record.reason, record.detail.split(", ")) == ("unsupported_surface", kinds)
    assert unsupported_faces(read_step(steps[name]), "planes") == kinds
    assert record.geouned_seconds == 0.0 and not list(tmp_path.glob("*.py"))


def test_an_unknown_filter_is_refused():
    with pytest.raises(ValueError, match="surfaces must be one of aligned, planes, not 'cones'"):
        unsupported_faces(None, "cones")


def test_a_chamfered_part_converts_and_verifies_under_the_planes_filter(steps, tmp_path):
    needs_freecad()
    record = convert_one(steps["chamfered"], tmp_path, PLANES)
    assert record.status == "converted", record
    assert record.cad_volume == pytest.approx(CHAMFERED_VOLUME, rel=1e-6)
    assert record.csg_volume == pytest.approx(record.cad_volume, rel=1e-6)
    cells = read_script_file(record.output).cells
    assert any(isinstance(h.surface, Plane) for c in cells for h in c.halfspaces)  # the chamfer stays tilted
    points = np.random.default_rng(0).uniform((-5, -5, -5), (45, 25, 25), (20_000, 3))
    assert (Part(cells).contains(points) == Part(CHAMFERED).contains(points)).mean() > 0.9999


def test_abc_parts_of_planes_and_axis_cylinders_convert_under_the_planes_filter(tmp_path):
    """Of the 10 unsupported ABC parts, the 2 with only planes (some tilted) and axis-parallel
    cylinders convert and verify (102 and 90 cells); the other 8 keep their reasons."""
    needs_freecad()
    folder = shared_data("abc-unsupported")
    summary = convert_all([folder], tmp_path, ConvertOptions(max_cells=200, surfaces="planes"), workers=1,
                          progress=False)  # fmt: skip
    assert (summary.converted, summary.rejected) == (2, {"unsupported_surface": 8})
    for r in read_manifest(tmp_path):
        if r["status"] == "converted":
            assert r["csg_volume"] == pytest.approx(r["cad_volume"], rel=1e-3) and r["faces"]["tilted plane"] > 0
            assert len(read_script_file(r["output"], Limits(max_cells=200)).cells) == r["cells"]
        else:
            kinds = set(r["detail"].split(", "))
            assert kinds and kinds <= {"tilted cylinder", "cone", "torus", "sphere", "bsplinesurface"}, r


def test_the_command_line_takes_the_filter_and_names_bad_flags():
    import argparse

    from csgpt.cli.convert import add_convert_options, options_from

    parser = argparse.ArgumentParser()
    add_convert_options(parser)
    assert options_from(parser.parse_args([])).surfaces == "aligned"
    assert options_from(parser.parse_args(["--surfaces", "planes"])) == ConvertOptions(surfaces="planes")
    with pytest.raises(SystemExit, match="--max-cells must be at most 1000.*; --time-limit must be positive"):
        options_from(parser.parse_args(["--max-cells", "5000", "--time-limit", "0"]))


def test_a_part_read_for_completion_keeps_its_chamfer(steps):
    """``csgpt complete``, ``edit`` and ``serve`` read a STEP file under the planes filter."""
    needs_freecad()
    from csgpt.complete.inputs import read_input

    script = read_input(steps["chamfered"])
    assert any(isinstance(h.surface, Plane) for c in script.cells for h in c.halfspaces)
    assert sum(cell_volume(c) for c in script.cells) == pytest.approx(CHAMFERED_VOLUME, rel=1e-6)


def test_a_part_read_for_completion_with_a_cone_is_refused_saying_what_to_do(steps):
    needs_freecad()
    from csgpt.complete.inputs import read_input

    with pytest.raises(CsgptError, match=r"did not convert \(unsupported_surface: cone\): csgpt takes planes, tilted"):
        read_input(steps["cone"])
