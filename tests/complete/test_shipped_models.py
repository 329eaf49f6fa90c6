"""The default models that ship in the package: present, small, and trained on today's format."""

import json

import pytest

from csgpt.complete import default_model_dir
from csgpt.train.prompts import PROMPT_FORMAT, format_fingerprint

pytest.importorskip("torch")
pytest.importorskip("xgrammar")

KINDS = {"no-text": False, "text": True}


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_a_shipped_model_matches_the_current_script_format(kind):
    folder = default_model_dir(KINDS[kind])
    card = json.loads((folder / "csgpt.json").read_text())
    assert card["prompt_format"] == PROMPT_FORMAT
    assert card["prompt"]["fingerprint"] == format_fingerprint(), (
        "the script writer or the prompt changed since this model was trained: "
        "retrain it with scripts/train-default-models.sh"
    )
    assert card["prompt"]["with_text"] is KINDS[kind]
    assert card["evaluation"]["table1"]["pairs"] > 0


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_a_shipped_tokenizer_splits_text_as_the_tokenizer_code_does(kind):
    from tokenizers import Tokenizer

    from csgpt.train.tokenizer import _pre_tokenizer

    folder = default_model_dir(KINDS[kind])
    card = json.loads((folder / "csgpt.json").read_text())
    shipped = Tokenizer.from_file(str(folder / "tokenizer.json")).pre_tokenizer
    current = _pre_tokenizer(card["config"]["pretokenizer"])
    sample = "S12 = openmc.ZCylinder(x0=20.5, y0=10.0, r=6.0)\nC3 = openmc.Cell(region=-S12 & +S6)\n"
    assert shipped.pre_tokenize_str(sample) == current.pre_tokenize_str(sample)


def test_the_shipped_models_fit_the_size_budget():
    from csgpt.edit import default_edit_model_dir

    folders = [default_model_dir(kind) for kind in KINDS.values()] + [default_edit_model_dir()]
    assert all(f.is_dir() for f in folders)
    total = sum(p.stat().st_size for folder in folders for p in folder.iterdir())
    assert total < 30e6


def test_the_default_model_completes_the_stud_plate_example():
    from pathlib import Path

    from csgpt.complete import complete

    example = Path(__file__).resolve().parents[2] / "examples" / "stud_plate_base.py"
    for seed in range(4):  # a sampled model may miss on one seed; the stud plate passed 3 of 4 when shipped
        result = complete(example, seed=seed)
        if result.best is not None:
            break
    assert result.best is not None, result.why_none()
    assert all(result.checks.values()) and len(result.cells) >= 1


def test_the_stud_plate_built_on_at_the_plates_top_and_the_studs_top_gets_a_stud_in_line():
    """With the CLI's settings, as `make demo` runs it: S7 (the studs' top) is the new stud's bound,
    S4 (the plate's top, studs on part of it) the face it stands on. Seed 1 found nothing before
    the studs' top could be a bound (every candidate's cell under S7, beside the plate)."""
    from pathlib import Path

    from csgpt.complete import complete
    from csgpt.csg.cells import Halfspace

    example = Path(__file__).resolve().parents[2] / "examples" / "stud_plate_base.py"
    result = complete(example, seed=1, fit=True, on_faces=True)
    assert result.best is not None, result.why_none()
    plate_top, studs_top = result.input.names["S4"], result.input.names["S7"]
    for cell in result.cells:
        assert Halfspace(plate_top, 1) in cell.halfspaces or Halfspace(studs_top, 1) in cell.halfspaces


SIMPLE_INPUTS = ("box.py", "upright_plate.py", "plate_with_hole.py", "cylinder.py")


@pytest.mark.parametrize("name", SIMPLE_INPUTS)
def test_the_default_model_completes_a_simple_input(name):
    """A box, an upright plate, a plate with a through hole, a cylinder, each with one face to build
    on (examples/simple), with the CLI's settings.

    Their speed is measured by bench/simple_inputs.py, not here.
    """
    from pathlib import Path

    from csgpt.complete import complete

    example = Path(__file__).resolve().parents[2] / "examples" / "simple" / name
    for seed in range(3):  # a sampled model may miss on one seed
        result = complete(example, seed=seed, fit=True, on_faces=True)
        if result.best is not None:
            break
    assert result.best is not None, result.why_none()
    assert all(result.checks.values()) and len(result.cells) >= 1
    assert result.best.stays_on_face, [c.overhang for c in result.candidates]  # not past the face's edges


def test_the_box_gets_an_answer_on_its_top_face_not_one_that_runs_past_its_end():
    """examples/simple/box.py at its top face, seed 0: the most likely candidate that passed is a
    bar that the model wrote running 10 mm past the box's end; the answer is that bar cut back to
    the end, a block on the face flush with it."""
    from pathlib import Path

    from csgpt.complete import complete
    from csgpt.csg.aligned import bounding_box

    box = Path(__file__).resolve().parents[2] / "examples" / "simple" / "box.py"
    result = complete(box, seed=0, fit=True, on_faces=True)
    passed = [c for c in result.candidates if c.passed]
    assert result.best is not None and result.best.overhang == 0.0
    assert result.best is max(passed, key=lambda c: c.log_prob)
    assert result.best.trimmed is not None and result.best.trimmed > 1.0  # as the model wrote it: past the end
    lo, hi = bounding_box(result.cells)
    assert lo[0] >= 0.0 and hi[0] <= 40.0 and lo[1] >= 0.0 and hi[1] <= 20.0 and lo[2] >= 10.0
    assert result.note == "block on top"


def test_the_default_model_completes_one_cell_of_a_real_part(tmp_path):
    """One cell of a real MFCAD part, with the faces its neighbour stands on to build on."""
    from csgpt.complete import complete
    from csgpt.convert.convert import ConvertOptions
    from csgpt.convert.runner import convert_all, read_manifest
    from csgpt.csg.contact import touching
    from csgpt.script import read_script_file, write_pair
    from tests.helpers import needs_freecad, shared_data

    step = shared_data("mfcad-aligned", "10-10-19.step")
    needs_freecad()
    convert_all([step], tmp_path / "parts", ConvertOptions(max_cells=100), workers=1, progress=False)
    (record,) = read_manifest(tmp_path / "parts")
    assert record["status"] == "converted", record
    cells = read_script_file(record["output"]).cells
    neighbour = next(c for c in cells[1:] if touching(cells[0], c))
    source, _ = write_pair(cells[:1], [neighbour])
    example = tmp_path / "one_cell.py"
    example.write_text(source)
    for seed in range(3):
        result = complete(example, seed=seed)
        if result.best is not None:
            break
    assert result.best is not None, result.why_none()
    assert all(result.checks.values()) and len(result.cells) >= 1


def test_with_a_text_each_passed_candidate_says_how_much_of_it_it_has():
    """The shipped text model on the box: the answer is chosen by the describer's reading of the text first."""
    from pathlib import Path

    from csgpt.complete import complete

    example = Path(__file__).resolve().parents[2] / "examples" / "simple" / "box.py"
    result = complete(example, text="cylindrical boss on top", seed=0)
    assert result.best is not None, result.why_none()
    passed = [c for c in result.candidates if c.passed]
    assert all(c.follows is not None and 0.0 <= c.follows <= 1.0 for c in passed)
    assert result.best.follows == max(c.follows for c in passed)


def test_a_whole_real_part_too_long_for_the_model_completes_at_the_top_face_it_is_told_of(tmp_path, capsys):
    """A 42-cell ABC part, as a user brings it: refused without surfaces, naming its top face;
    completed at that face, cut to fit the model, and written whole with the completion."""
    import re

    from csgpt.cli import main
    from csgpt.script import read_script_file
    from csgpt.script.reader import read_completion_file
    from tests.helpers import needs_freecad, shared_data

    step = shared_data("abc-aligned-large", "00001484.step")
    needs_freecad()
    assert main(["complete", str(step), "-o", str(tmp_path / "none")]) == 2
    refusal = capsys.readouterr().err
    top = re.search(r"--reuse (S\d+) to build on its top face", refusal)
    assert top is not None, refusal
    for seed in range(3):
        out = tmp_path / f"seed-{seed}"
        status = main(["complete", str(step), "--reuse", top[1], "--seed", str(seed), "-o", str(out), "--no-render"])
        if status == 0:
            break
    assert status == 0, capsys.readouterr().err
    report = json.loads((out / "report.json").read_text())
    assert report["input_cells"]["whole"] == 42 > report["input_cells"]["prompted"]
    added = read_completion_file(out / "completion.py", read_script_file(out / "input.py")).cells
    assert len(read_script_file(out / "part.py").cells) == 42 + len(added) and added


def _completed_at(step, face: str, tmp_path):
    """The output folder of `csgpt complete STEP --reuse FACE` with the first of seeds 0..2 that passes."""
    from csgpt.cli import main

    for seed in range(3):  # a sampled model may miss on one seed
        out = tmp_path / f"seed-{seed}"
        status = main(["complete", str(step), "--reuse", face, "--seed", str(seed), "-o", str(out), "--no-render"])
        if status == 0:
            return out
    raise AssertionError(f"no seed of 0..2 completed {step.name} at {face}")


def test_a_real_part_of_more_than_100_cells_is_completed_at_its_top_face(tmp_path):
    """ABC's 00000060 (a clip with chamfers: 102 of GEOUNED's cells), refused as too large until the
    reader took 400: converted, prompted as the box under its top face, built on there."""
    from csgpt.csg.aligned import bounding_box
    from csgpt.script import read_script_file
    from tests.helpers import needs_freecad, shared_data

    step = shared_data("abc-unsupported", "00000060.step")
    needs_freecad()
    out = _completed_at(step, "S64", tmp_path)
    report = json.loads((out / "report.json").read_text())
    assert report["input_cells"]["whole"] == 102 and report["input_cells"]["prompted"] == 1
    part = read_script_file(out / "part.py")
    added = part.cells[102:]
    assert added and bounding_box(added)[0][2] >= bounding_box(part.cells[:102])[1][2] - 1e-6  # on the top face


def test_a_real_part_is_built_on_at_the_top_face_picked_not_beside_it(tmp_path):
    """An MFCAD block (38 cells, 10 mm across) at its top face, through the CLI: the answer sits on
    the face, the whole part and the answer written as one sound part."""
    from csgpt.cad.checks import check_cells
    from csgpt.csg.aligned import bounding_box
    from csgpt.script import read_script_file
    from tests.helpers import needs_freecad, shared_data

    step = shared_data("mfcad-aligned", "10-10-10-10-14-23.step")
    needs_freecad()
    out = _completed_at(step, "S2", tmp_path)
    report = json.loads((out / "report.json").read_text())
    whole = report["input_cells"]["whole"]
    part = read_script_file(out / "part.py")
    added = part.cells[whole:]
    assert report["input_cells"]["prompted"] == 1 and added  # the box under the face
    top = bounding_box(part.cells[:whole])[1][2]
    assert top == 10.0 and bounding_box(added)[0][2] >= top - 1e-6  # on the top face, not beside the block
    checked = check_cells(part.cells)
    assert checked.cells_valid and checked.overlap_free and checked.connected


def test_a_chamfered_step_part_is_completed_with_its_tilted_planes(tmp_path, capsys):
    """A part with chamfers and a wedge (tilted planes), as a STEP file a user brings: converted
    with its chamfers kept, refused without surfaces naming the face to build on (its bottom: the
    wedge leaves it no top face), completed at that face, prompted as the box of the cells under it."""
    import re

    from csgpt.cad.checks import check_cells
    from csgpt.cad.export import write_step
    from csgpt.cli import main
    from csgpt.csg.surfaces import Plane
    from csgpt.examples import EXAMPLES
    from csgpt.script import read_script_file
    from tests.helpers import needs_freecad

    needs_freecad()
    step = write_step(EXAMPLES["chamfered_block"]().cells, tmp_path / "chamfered_block.step")
    assert main(["complete", str(step), "-o", str(tmp_path / "none")]) == 2
    refusal = capsys.readouterr().err
    top = re.search(r"--reuse (S\d+) to build on its bottom face", refusal)
    assert top is not None, refusal
    for seed in range(3):
        out = tmp_path / f"seed-{seed}"
        status = main(["complete", str(step), "--reuse", top[1], "--seed", str(seed), "-o", str(out), "--no-render"])
        if status == 0:
            break
    assert status == 0, capsys.readouterr().err
    report = json.loads((out / "report.json").read_text())
    part = read_script_file(out / "part.py")
    whole = report["input_cells"]["whole"]
    assert report["input_cells"]["prompted"] == 1 < whole  # its box under the face: tilted planes are not prompted
    assert any(isinstance(h.surface, Plane) for c in part.cells[:whole] for h in c.halfspaces)
    assert len(part.cells) > whole
    checked = check_cells(part.cells)
    assert checked.cells_valid and checked.overlap_free and checked.connected


def test_an_upright_plate_is_built_on_at_its_top_as_a_block(tmp_path, capsys):
    """The upright plate of examples/simple (40 x 10 x 120 mm) at its top face, through the CLI:
    shown as a block 40 mm deep in the model's frame (shown the plate, the model wrote cells from
    its foot up beside it, and 2 of 3 seeds found no answer in 60 s), the answer on the top face,
    the whole written as one sound part."""
    from pathlib import Path

    from csgpt.cad.checks import check_cells
    from csgpt.cli import main
    from csgpt.csg.aligned import bounding_box
    from csgpt.script import read_script_file

    plate = Path(__file__).resolve().parents[2] / "examples" / "simple" / "upright_plate.py"
    for seed in range(3):
        out = tmp_path / f"seed-{seed}"
        status = main(["complete", str(plate), "--seed", str(seed), "-o", str(out), "--no-render", "--no-step"])
        if status == 0:
            break
    assert status == 0
    said = capsys.readouterr()
    assert "prompting the box of the input's cells under the faces to build on: the box is deeper" in said.err
    note = json.loads((out / "report.json").read_text())["note"]
    assert note and f"best: {note}, " in said.out  # what the answer is, in the describer's words
    assert "S6 = openmc.ZPlane(z0=40.0)" in (out / "input.py").read_text()  # 40 mm deep, not 120
    part = read_script_file(out / "part.py")
    assert bounding_box(part.cells[1:])[0][2] >= 120.0 - 1e-6  # on the top face, not beside the plate
    checked = check_cells(part.cells)
    assert checked.cells_valid and checked.overlap_free and checked.connected


def test_a_block_of_geouneds_decimals_is_shown_whole_and_built_on_flush_with_its_sides():
    """A block 31.739988 x 12.304512 x 17.933336 mm at its top face: the model is shown 32 x 12 x 18,
    and a side it builds flush with is the block's own plane, not one 0.26 mm beside it."""
    from csgpt.cad.checks import check_cells
    from csgpt.complete import complete
    from csgpt.csg.surfaces import AxisPlane
    from csgpt.script import read_script

    sides = [("X", 0.0), ("X", 31.739988), ("Y", 0.0), ("Y", 12.304512), ("Z", 0.0), ("Z", 17.933336)]
    block = read_script(
        "# reuse: S6\nimport openmc\n"
        + "".join(f"S{i + 1} = openmc.{k}Plane({k.lower()}0={v})\n" for i, (k, v) in enumerate(sides))
        + "C1 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)\n"
    )
    for seed in range(3):
        result = complete(block, seed=seed, fit=True, on_faces=True)
        if result.best is not None:
            break
    assert result.best is not None, result.why_none()
    shown = [line for line in result.input_script.splitlines() if "Plane(" in line]
    assert [line.split("=")[-1] for line in shown] == ["0.0)", "32.0)", "0.0)", "12.0)", "0.0)", "18.0)"]
    (own,) = block.cells
    planes = {(s.axis, s.offset) for s in own.surfaces}
    used = [(s.axis, s.offset) for c in result.cells for s in c.surfaces if isinstance(s, AxisPlane)]
    assert any(p in planes for p in used if p[1] != 0.0 and p != (2, 17.933336))  # flush with a far side
    near_misses = [p for p in used if p not in planes and any(a == p[0] and abs(o - p[1]) < 0.5 for a, o in planes)]
    assert not near_misses
    checked = check_cells((own, *result.cells))
    assert checked.cells_valid and checked.overlap_free and checked.connected
