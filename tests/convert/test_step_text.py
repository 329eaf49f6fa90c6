"""The screen of a STEP file's text: face kinds read without the CAD kernel, trusted only where certain."""

import math
import random
import re
from pathlib import Path

import pytest

from csgpt.convert import convert as convert_module
from csgpt.convert.convert import ConvertOptions, convert_one
from csgpt.convert.step_file import read_step, unsupported_faces
from csgpt.convert.step_text import read_step_text, scan_step
from csgpt.examples import EXAMPLES
from tests.convert.test_surfaces import CHAMFERED

KICAD_MODELS = Path("/usr/share/kicad/3dmodels")
PLANES = ConvertOptions(surfaces="planes")


def _write(shape, path: Path) -> Path:
    from OCP.Interface import Interface_Static
    from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer

    writer = STEPControl_Writer()
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    writer.Transfer(shape, STEPControl_AsIs)
    writer.Write(str(path))
    return path


def _assembly(shape, angle: float, path: Path) -> Path:
    """The shape placed once in an assembly, turned by ``angle`` about z (an ITEM_DEFINED_TRANSFORMATION)."""
    from OCP.gp import gp_Ax1, gp_Dir, gp_Pnt, gp_Trsf
    from OCP.Interface import Interface_Static
    from OCP.STEPCAFControl import STEPCAFControl_Writer
    from OCP.STEPControl import STEPControl_AsIs
    from OCP.TCollection import TCollection_ExtendedString
    from OCP.TDocStd import TDocStd_Document
    from OCP.TopLoc import TopLoc_Location
    from OCP.XCAFDoc import XCAFDoc_DocumentTool

    turn = gp_Trsf()
    turn.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), angle)
    doc = TDocStd_Document(TCollection_ExtendedString("XmlOcaf"))
    tool = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    assembly = tool.NewShape()
    tool.AddComponent(assembly, tool.AddShape(shape, False), TopLoc_Location(turn))
    tool.UpdateAssemblies()
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    writer = STEPCAFControl_Writer()
    writer.Transfer(doc, STEPControl_AsIs)
    writer.Write(str(path))
    return path


@pytest.fixture(scope="module")
def steps(tmp_path_factory):
    """STEP files the project makes, one or more of each face kind the kernel names."""
    pytest.importorskip("OCP")
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut, BRepAlgoAPI_Fuse
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_NurbsConvert
    from OCP.BRepPrimAPI import (
        BRepPrimAPI_MakeBox,
        BRepPrimAPI_MakeCone,
        BRepPrimAPI_MakeCylinder,
        BRepPrimAPI_MakeSphere,
        BRepPrimAPI_MakeTorus,
    )
    from OCP.gp import gp_Ax2, gp_Ax3, gp_Cone, gp_Dir, gp_Pnt

    from csgpt.cad.export import write_step

    folder = tmp_path_factory.mktemp("steps")
    block = BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), 40.0, 20.0, 10.0).Shape()
    tilted = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(20, 10, -5), gp_Dir(0.3, 0.0, 1.0)), 3.0, 30.0).Shape()
    cone = BRepPrimAPI_MakeCone(gp_Ax2(gp_Pnt(20, 10, 10), gp_Dir(0, 0, 1)), 6.0, 2.0, 8.0).Shape()
    conical_face = BRepBuilderAPI_MakeFace(gp_Cone(gp_Ax3(), 0.3, 5.0), 0.0, math.pi, 0.0, 4.0).Shape()
    return {
        "flange": write_step(EXAMPLES["flange"]().cells, folder / "flange.step"),
        "pillar_block": write_step(EXAMPLES["pillar_block"]().cells, folder / "pillar_block.step"),
        "chamfered": write_step(CHAMFERED, folder / "chamfered.step"),
        "tilted_hole": _write(BRepAlgoAPI_Cut(block, tilted).Shape(), folder / "tilted_hole.step"),
        "cone": _write(BRepAlgoAPI_Fuse(block, cone).Shape(), folder / "cone.step"),
        "sphere_torus": _write(
            BRepAlgoAPI_Fuse(BRepPrimAPI_MakeSphere(5.0).Shape(), BRepPrimAPI_MakeTorus(12.0, 2.0).Shape()).Shape(),
            folder / "sphere_torus.step",
        ),
        "rational": _write(BRepBuilderAPI_NurbsConvert(BRepPrimAPI_MakeSphere(5.0).Shape()).Shape(), folder / "r.step"),
        "turned": _assembly(block, math.pi / 6, folder / "turned.step"),
        "quarter_turned": _assembly(block, math.pi / 2, folder / "quarter_turned.step"),
        "face_only": _write(conical_face, folder / "face_only.step"),
    }


@pytest.mark.parametrize(
    "name", ["flange", "pillar_block", "chamfered", "tilted_hole", "cone", "sphere_torus", "rational", "quarter_turned"]
)
def test_the_text_gives_every_face_the_kernels_kind(steps, name):
    text = scan_step(steps[name])
    assert text is not None and text.solid and text.oriented
    assert text.faces == read_step(steps[name]).faces
    for surfaces in ("aligned", "planes"):
        assert text.unsupported(surfaces) == unsupported_faces(read_step(steps[name]), surfaces)


def test_a_rational_spline_written_as_a_complex_instance_is_a_spline(steps):
    assert b"RATIONAL_B_SPLINE_SURFACE" in steps["rational"].read_bytes()
    assert scan_step(steps["rational"]).faces == {"bsplinesurface": 1}


def test_a_file_the_text_rejects_never_reaches_the_kernel_or_geouned(steps, tmp_path, monkeypatch):
    def kernel(*_):
        raise AssertionError("the kernel read a file that its text rejects")

    monkeypatch.setattr(convert_module, "read_step", kernel)
    record = convert_one(steps["cone"], tmp_path, PLANES)
    assert (record.status, record.reason, record.detail) == ("rejected", "unsupported_surface", "cone")
    assert record.screened and record.faces == dict(read_step(steps["cone"]).faces)
    assert record.geouned_seconds == 0.0 and record.cad_volume is None and not list(tmp_path.glob("*.py"))
    record = convert_one(steps["chamfered"], tmp_path)
    assert (record.reason, record.detail, record.screened) == ("unsupported_surface", "tilted plane", True)


def test_a_turned_placement_leaves_tilt_to_the_kernel(steps, tmp_path):
    """A box turned by 30 degrees in an assembly: its planes are axis-aligned where the file writes
    them and tilted where the kernel places them; the text claims nothing, the kernel rejects."""
    assert b"ITEM_DEFINED_TRANSFORMATION" in steps["turned"].read_bytes()
    text = scan_step(steps["turned"])
    assert not text.oriented and text.faces == {"unknown": 6} and text.unsupported("aligned") == []
    record = convert_one(steps["turned"], tmp_path)
    assert (record.reason, record.detail, record.screened) == ("unsupported_surface", "tilted plane", False)
    assert record.faces == {"tilted plane": 4, "plane": 2}


def test_an_instance_the_text_cannot_read_is_left_to_the_kernel(steps, tmp_path):
    """A ';' inside the name of the chamfer's plane cuts that instance short: its face has no kind
    here, nothing is proved, and the kernel rejects the file as before."""
    data = steps["chamfered"].read_bytes()
    assert read_step_text(data).faces["tilted plane"] == 1
    planes = re.findall(rb"#(\d+) = PLANE\('',", data)
    edited = data
    for number in planes:
        edited = edited.replace(b"#" + number + b" = PLANE('',", b"#" + number + b" = PLANE('a;b',")
    path = tmp_path / "named.step"
    path.write_bytes(edited)
    assert scan_step(path).faces["unknown"] == len(planes) and scan_step(path).unsupported() == []
    record = convert_one(path, tmp_path / "parts")
    assert (record.reason, record.detail, record.screened) == ("unsupported_surface", "tilted plane", False)


def test_files_without_a_solid_or_not_step_keep_the_kernels_reason(steps, tmp_path):
    text = scan_step(steps["face_only"])
    assert text.faces == {"cone": 1} and not text.solid and text.unsupported() == []
    assert convert_one(steps["face_only"], tmp_path).reason == "unreadable"
    garbage = tmp_path / "garbage.step"
    garbage.write_text("ISO-10303-21; not really")
    assert scan_step(garbage).faces == {} and scan_step(tmp_path / "missing.step") is None
    assert read_step_text(b"solid ascii stl") is None
    assert convert_one(garbage, tmp_path).reason == "unreadable"


def test_an_unknown_filter_is_refused(steps):
    with pytest.raises(ValueError, match="surfaces must be one of aligned, planes, not 'cones'"):
        scan_step(steps["cone"]).unsupported("cones")


def test_the_text_agrees_with_the_kernel_on_kicad_models():
    """On a seeded sample of KiCad's models, whatever the text rejects the kernel rejects for the same kinds."""
    if not KICAD_MODELS.is_dir():
        pytest.skip(f"{KICAD_MODELS} is absent: KiCad's STEP models come from `make kicad` (a 379 MB package)")
    files = sorted(KICAD_MODELS.rglob("*.step"))
    screened = 0
    for path in random.Random(0).sample(files, 24):
        text, step = scan_step(path), read_step(path)
        for surfaces in ("aligned", "planes"):
            proved = text.unsupported(surfaces)
            screened += bool(proved)
            assert set(proved) <= set(unsupported_faces(step, surfaces)), (path, surfaces)
    assert screened >= 24  # most of them are proved from the text under one filter or both
