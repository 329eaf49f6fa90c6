"""The input of a completion is checked before a model is loaded: bad settings, paths and parts are refused.

Every refusal here comes before the model is loaded, so these tests name a model folder that
does not exist: loading it would fail with another message.
"""

import re
from pathlib import Path

import pytest

from csgpt.cli import main
from csgpt.complete import complete
from csgpt.complete.inputs import read_input
from csgpt.errors import CsgptError

PLANES = (
    "S1 = openmc.XPlane(x0=0.0)\nS2 = openmc.XPlane(x0=10.0)\nS3 = openmc.YPlane(y0=0.0)\n"
    "S4 = openmc.YPlane(y0=10.0)\nS5 = openmc.ZPlane(z0=0.0)\nS6 = openmc.ZPlane(z0=10.0)\n"
)
BOX = "+S1 & -S2 & +S3 & -S4 & +S5 & -S6"
VALID = (
    f"# reuse: S6\nimport openmc\n{PLANES}S7 = openmc.ZPlane(z0=20.0)\n"
    f"C1 = openmc.Cell(region={BOX})\nC2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S6 & -S7)\n"
)
INVALID = {
    "overlapping": (
        f"# reuse: S6\nimport openmc\n{PLANES}C1 = openmc.Cell(region={BOX})\nC2 = openmc.Cell(region={BOX})\n",
        "C1 and C2 overlap by 1000 mm^3",
    ),
    "empty": (
        f"# reuse: S6\nimport openmc\n{PLANES}C1 = openmc.Cell(region={BOX})\n"
        "C2 = openmc.Cell(region=+S2 & -S1 & +S3 & -S4 & +S5 & -S6)\n",
        "C2 is empty",
    ),
    "unbounded": (
        f"# reuse: S6\nimport openmc\n{PLANES}C1 = openmc.Cell(region={BOX})\nC2 = openmc.Cell(region=+S6)\n",
        "C2 is unbounded",
    ),
    "in pieces": (  # a second box 10 mm above the first: the first cells of a real part can be like this
        f"# reuse: S6\nimport openmc\n{PLANES}S7 = openmc.ZPlane(z0=20.0)\nS8 = openmc.ZPlane(z0=30.0)\n"
        f"C1 = openmc.Cell(region={BOX})\nC2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S7 & -S8)\n",
        "its cells are 2 pieces that do not touch (C1 | C2)",
    ),
}


@pytest.fixture
def no_model(tmp_path):
    return tmp_path / "no-model"


@pytest.mark.parametrize("kind", INVALID)
def test_an_invalid_input_is_refused_before_sampling(tmp_path, no_model, kind):
    text, problem = INVALID[kind]
    path = tmp_path / f"{kind}.py"
    path.write_text(text)
    with pytest.raises(CsgptError) as info:
        complete(path, model=no_model)
    message = str(info.value)
    assert message.startswith(f"{path}: the input is not a valid part") and problem in message
    assert "csgpt check" in message  # what to do next
    with pytest.raises(CsgptError, match=re.escape(problem)):
        complete(text, model=no_model)


def test_a_valid_input_goes_on_to_the_model(no_model):
    with pytest.raises(CsgptError, match="does not exist"):
        complete(VALID, model=no_model)


def test_the_command_exits_2_on_an_invalid_input_and_writes_nothing(tmp_path, no_model, capsys):
    path = tmp_path / "overlap.py"
    path.write_text(INVALID["overlapping"][0])
    out = tmp_path / "out"
    assert main(["complete", str(path), "-o", str(out), "--model", str(no_model)]) == 2
    err = capsys.readouterr().err
    assert "C1 and C2 overlap" in err and "checks passed" not in err
    assert not out.exists()


@pytest.mark.parametrize(
    ("settings", "messages"),
    [
        ({"num_candidates": 0}, ["num_candidates (--num-candidates) must be at least 1, not 0"]),
        ({"num_candidates": -1}, ["must be at least 1, not -1"]),
        (
            {"max_new_tokens": 0, "temperature": -1.0, "redraws": -2},
            ["max_new_tokens", "temperature", "redraws"],  # every problem at once
        ),
        ({"temperature": float("nan")}, ["temperature (--temperature) must be 0 or more"]),
    ],
)
def test_settings_that_cannot_sample_are_refused(no_model, settings, messages):
    with pytest.raises(CsgptError) as info:
        complete(VALID, model=no_model, **settings)
    assert all(m in str(info.value) for m in messages), str(info.value)


@pytest.mark.parametrize("value", ["0", "-1"])
def test_the_command_refuses_no_candidates(tmp_path, no_model, capsys, value):
    path = tmp_path / "in.py"
    path.write_text(VALID)
    assert main(["complete", str(path), "-o", str(tmp_path / "o"), "--model", str(no_model), "--num-candidates", value])
    assert "--num-candidates" in capsys.readouterr().err


def test_a_folder_is_not_called_missing(tmp_path):
    with pytest.raises(CsgptError, match="is a folder"):
        read_input(tmp_path)
    with pytest.raises(CsgptError, match="is a folder"):
        read_input(str(tmp_path))
    with pytest.raises(CsgptError, match="no such file"):
        read_input(tmp_path / "missing.py")


def test_a_file_without_end_is_refused_unread():
    with pytest.raises(CsgptError, match="the script is over"):
        read_input("/dev/zero")


def test_a_path_that_names_openmc_is_a_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "openmc_plate.py").write_text(VALID)
    script = read_input("parts/openmc_plate.py")
    assert len(script.cells) == 2
    with pytest.raises(CsgptError, match="parts/openmc_missing.py: no such file"):
        read_input("parts/openmc_missing.py")


def test_a_rewritten_input_that_does_not_read_back_is_named_by_its_file(tmp_path, no_model):
    # A radius the format's 6 decimals write as 0.0: the input reads, its rewrite does not.
    text = VALID.replace(
        "S7 = openmc.ZPlane(z0=20.0)\n", "S7 = openmc.ZPlane(z0=20.0)\nS9 = openmc.ZCylinder(r=1e-7)\n"
    )
    text = text.replace("+S6 & -S7)", "+S6 & -S7 & -S9)")
    path = tmp_path / "tiny_radius.py"
    path.write_text(text)
    with pytest.raises(CsgptError) as info:
        complete(path, model=no_model)
    message = str(info.value)
    assert message.startswith(f"{path}: surface S9 ") and "radius must be positive" in message
    assert "<script>" not in message


def test_a_huge_reuse_name_is_not_echoed_whole(no_model):
    name = "S" + "1" * 1_000_000
    with pytest.raises(CsgptError, match="not defined by the input") as info:
        complete(VALID, [name], model=no_model)
    assert len(str(info.value)) < 300


def test_a_byte_order_mark_is_allowed(tmp_path, no_model):
    path = tmp_path / "bom.py"
    path.write_bytes(b"\xef\xbb\xbf" + VALID.encode())
    assert read_input(path).reuse  # the reuse line after the mark is read
    with pytest.raises(CsgptError, match="does not exist"):
        complete(path, model=no_model)


EXAMPLES_DIR = Path(__file__).resolve().parents[2] / "examples"


def test_first_cells_keep_their_surfaces_names_and_the_reuse_they_still_have():
    from csgpt.complete.inputs import first_cells

    script = read_input(EXAMPLES_DIR / "stud_plate_base.py")  # reuse S4 S7; S7 is only in C2 and C3
    kept = first_cells(script, 1)
    assert kept.cells == script.cells[:1]
    assert set(kept.names) == {"S1", "S2", "S3", "S4", "S5", "S6"} and kept.names["S4"] == script.names["S4"]
    assert kept.reuse == (script.names["S4"],)
    with pytest.raises(CsgptError, match="the input has 3 cells: keep 1..3 of them, not 4"):
        first_cells(script, 4)


def test_cli_cells_keeps_the_first_cells_and_refuses_a_bad_count(model_dir, tmp_path, capsys):
    status = main(["complete", str(EXAMPLES_DIR / "stud_plate_base.py"), "--cells", "9", "-o", str(tmp_path / "o"),
                   "--model", str(model_dir)])  # fmt: skip
    assert status == 2 and "keep 1..3 of them, not 9" in capsys.readouterr().err


def test_cells_around_the_reuse_surfaces_keep_what_a_completion_builds_on():
    from csgpt.complete.inputs import cells_around
    from csgpt.csg.surfaces import XPlane, ZCylinder
    from csgpt.examples import EXAMPLES
    from csgpt.script import write_script

    script = read_input(write_script(EXAMPLES["stud_plate"]().cells))  # the plate C1, then its studs C2..C7
    stud = script.cells[4]
    side = next(s for s in stud.surfaces if isinstance(s, ZCylinder))
    kept = cells_around(script, [side], 2)  # a stud's side: that stud, then the plate it stands on
    assert set(kept.cells) == {stud, script.cells[0]}
    assert kept.cells[0] == script.cells[0]  # in the script's order
    assert len(cells_around(script, [side], 7).cells) == 7
    with pytest.raises(CsgptError, match="no cell of the input is bounded by the reuse surfaces"):
        cells_around(script, [XPlane(99.0)], 1)


def test_an_input_without_reuse_is_refused_naming_its_outer_faces(no_model):
    # A 10 mm box with a stack on top (S7, z = 20), one of its planes inside (S6), and a hole: the
    # planes on its box are named top first, the inner one and the hole's cylinder are not.
    hole = "S8 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0)\n"
    text = VALID.removeprefix("# reuse: S6\n").replace(
        "S7 = openmc.ZPlane(z0=20.0)\n", f"S7 = openmc.ZPlane(z0=20.0)\n{hole}"
    )
    text = text.replace(f"region={BOX})", f"region={BOX} & +S8)")
    with pytest.raises(CsgptError) as info:
        complete(text, model=no_model)
    message = str(info.value)
    assert "--reuse S7 to build on its top face" in message
    faces = message.split("its outer faces are ")[1].split(" (all its surfaces")[0]
    assert faces == (
        "S7 top (z = 20), S5 bottom (z = 0), S1 -x side (x = 0), S2 +x side (x = 10), S3 -y side (y = 0), "
        "S4 +y side (y = 10)"
    )
    assert "S1..S8" in message


def test_the_box_of_the_cells_under_faces_to_build_on_stands_for_a_part_at_those_faces():
    from csgpt.complete.inputs import face_envelope
    from csgpt.csg.cells import Halfspace
    from csgpt.csg.shapes import box
    from csgpt.script import read_script, write_script
    from csgpt.script.reuse import input_sides

    slab, block = box((0, 0, 0), (20, 10, 5)), box((0, 0, 5), (10, 10, 8))  # a step: a block on half a slab
    script = read_script(write_script([slab, block]))
    z5, z8, x20 = block.halfspaces[4].surface, block.halfspaces[5].surface, slab.halfspaces[1].surface

    def envelope(*reuse):
        found = face_envelope(script, reuse, input_sides(script.cells, reuse))
        return None if found is None else found.cells

    assert envelope(z8) == (block,)  # the top face: the block under it
    assert envelope(x20) == (slab,)  # the +x end: the slab
    assert envelope(z8, x20) == (box((0, 0, 0), (20, 10, 8)),)  # both: the box of both cells
    assert input_sides(script.cells, (z5,)) == {Halfspace(z5, -1)}  # the block stands on half the slab's top
    assert envelope(z5) is None  # but the slab's box does not stand for the part there: the block is on it
    cylinder = read_script((Path(__file__).parents[2] / "examples" / "simple" / "cylinder.py").read_text())
    side, top = cylinder.names["S1"], cylinder.names["S3"]
    assert face_envelope(cylinder, (side,), input_sides(cylinder.cells, (side,))) is None  # not a plane
    assert face_envelope(cylinder, (top,), input_sides(cylinder.cells, (top,))).cells == (
        box((-15, -15, 0), (15, 15, 8)),
    )
