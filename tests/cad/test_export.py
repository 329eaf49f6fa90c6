"""STEP, STL and GLB files of parts: the STEP read back holds the cells' exact volume."""

import json
import struct
from pathlib import Path

import numpy as np
import pytest

from csgpt.csg import cell_volume
from csgpt.errors import CsgptError, GeometryError
from csgpt.examples import EXAMPLES

pytest.importorskip("OCP", reason="export needs the CAD kernel: pip install 'csgpt[cad]'")

from csgpt.cad.export import STEP_VOLUME_TOLERANCE, export_part, read_step, write_glb, write_step  # noqa: E402
from csgpt.cad.solids import shape_volume  # noqa: E402

ROOT = Path(__file__).parents[2]
GOLDEN = ROOT / "tests" / "script" / "golden"


def read_glb(path):
    """The JSON document and each mesh's (positions, normals, triangles) of a GLB file."""
    data = Path(path).read_bytes()
    magic, version, length = struct.unpack("<4sII", data[:12])
    assert (magic, version, length) == (b"glTF", 2, len(data))
    json_length, kind = struct.unpack("<I4s", data[12:20])
    assert kind == b"JSON" and json_length % 4 == 0
    document = json.loads(data[20 : 20 + json_length])
    at = 20 + json_length
    bin_length, kind = struct.unpack("<I4s", data[at : at + 8])
    assert kind == b"BIN\0" and bin_length == document["buffers"][0]["byteLength"]
    blob = data[at + 8 : at + 8 + bin_length]

    def accessor(k):
        a = document["accessors"][k]
        view = document["bufferViews"][a["bufferView"]]
        dtype, width = {5126: ("<f4", 3), 5125: ("<u4", 1)}[a["componentType"]]
        raw = np.frombuffer(blob, dtype=dtype, count=a["count"] * width, offset=view["byteOffset"])
        return raw.reshape(-1, width) if width > 1 else raw.reshape(-1, 3)

    meshes = []
    for mesh in document["meshes"]:
        p = mesh["primitives"][0]
        meshes.append(
            (accessor(p["attributes"]["POSITION"]), accessor(p["attributes"]["NORMAL"]), accessor(p["indices"]))
        )
    return document, meshes


def mesh_volume(vertices, triangles):
    a, b, c = (vertices[triangles[:, k]].astype(float) for k in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_step_round_trip_holds_the_exact_volume(tmp_path, name):
    cells = EXAMPLES[name]().cells
    exact = sum(cell_volume(c) for c in cells)
    report = export_part(cells[:1], cells[1:], tmp_path / f"{name}.step")
    assert report.ok and report.cells == len(cells)
    read_back = shape_volume(read_step(tmp_path / f"{name}.step"))
    assert abs(read_back - exact) <= STEP_VOLUME_TOLERANCE * exact
    only = export_part(cells[:1], cells[1:], tmp_path / f"{name}-output.stp", only_output=True)
    assert only.ok and only.cells == len(cells) - 1
    assert abs(only.file_volume - sum(cell_volume(c) for c in cells[1:])) <= STEP_VOLUME_TOLERANCE * only.volume


def test_step_file_is_mm_and_written_atomically(tmp_path):
    path = write_step(EXAMPLES["boss_plate"]().cells, tmp_path / "deep" / "boss.step")
    text = path.read_text(errors="replace")
    assert text.startswith("ISO-10303-21") and "MILLI" in text
    assert not list(path.parent.glob(".*.tmp"))


@pytest.mark.parametrize("suffix", [".stl", ".glb"])
def test_meshes_enclose_the_cells_volume(tmp_path, suffix):
    cells = EXAMPLES["manifold"]().cells
    report = export_part(cells[:1], cells[1:], tmp_path / f"manifold{suffix}")
    assert report.ok and report.relative_error < 5e-3 and report.path.stat().st_size > 1000


def test_glb_has_a_coloured_mesh_per_cell(tmp_path):
    cells = EXAMPLES["pillar_block"]().cells
    export_part(cells[:4], cells[4:], tmp_path / "pillar.glb")
    document, meshes = read_glb(tmp_path / "pillar.glb")
    assert [m["name"] for m in document["meshes"]] == [f"C{i + 1}" for i in range(10)]
    colours = [m["pbrMetallicRoughness"]["baseColorFactor"] for m in document["materials"]]
    assert all(c[0] == c[1] == c[2] for c in colours[:4]) and all(c[1] > c[0] for c in colours[4:])
    root = document["nodes"][0]
    assert root["scale"] == [0.001] * 3 and len(root["children"]) == 10
    for cell, (vertices, normals, triangles) in zip(cells, meshes):
        assert abs(mesh_volume(vertices, triangles) - cell_volume(cell)) <= 5e-3 * cell_volume(cell)
        assert np.allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-3)
    names = write_glb(cells[:2], tmp_path / "two.glb")
    assert len(read_glb(names)[1]) == 2


def test_what_cannot_be_exported_is_refused(tmp_path):
    from csgpt.csg.cells import Cell, Halfspace
    from csgpt.csg.surfaces import ZPlane

    cells = EXAMPLES["boss_plate"]().cells
    with pytest.raises(CsgptError, match="unknown format"):
        export_part(cells, (), tmp_path / "part.obj")
    with pytest.raises(GeometryError, match="C3 is unbounded"):
        export_part(cells, (Cell((Halfspace(ZPlane(25.0), 1),)),), tmp_path / "part.step")
    with pytest.raises(CsgptError, match="no output cells"):
        export_part(cells, (), tmp_path / "part.step", only_output=True)
    assert not list(tmp_path.iterdir())


def test_export_command(monkeypatch, tmp_path, capsys):
    from csgpt import cli
    from csgpt.cli import export as export_command

    if export_command not in cli.COMMANDS:
        monkeypatch.setattr(cli, "COMMANDS", (*cli.COMMANDS, export_command))
    pair = [str(GOLDEN / "manifold_input.py"), str(GOLDEN / "manifold_output.py")]
    assert cli.main(["export", *pair, "-o", str(tmp_path / "m.step")]) == 0
    assert "3 cells" in capsys.readouterr().out
    assert cli.main(["export", *pair, "-o", str(tmp_path / "out.glb"), "--only-output"]) == 0
    assert len(read_glb(tmp_path / "out.glb")[1]) == 2
    assert cli.main(["export", str(ROOT / "examples" / "hostile" / "loop.py"), "-o", str(tmp_path / "x.step")]) == 2
    assert "loop.py:" in capsys.readouterr().err


def test_a_part_with_tilted_planes_exports_with_its_exact_volume(tmp_path):
    import math

    from csgpt.csg.cells import Cell
    from csgpt.csg.surfaces import ZCylinder
    from csgpt.csg.volume import cell_volume

    plate, wedge = EXAMPLES["chamfered_block"]().cells
    solid_plate = Cell(tuple(h for h in plate.halfspaces if not isinstance(h.surface, ZCylinder)))
    hole = math.pi * 6.0**2 * 12.0  # the hole meets no chamfer
    exact = cell_volume(solid_plate) - hole + cell_volume(wedge)
    step = export_part((plate,), (wedge,), tmp_path / "chamfered.step")
    assert abs(shape_volume(read_step(step.path)) - exact) <= 1e-6 * exact
    glb = export_part((plate,), (wedge,), tmp_path / "chamfered.glb")
    document, meshes = read_glb(glb.path)
    assert len(meshes) == 2 and all(len(m[2]) > 0 for m in meshes)
