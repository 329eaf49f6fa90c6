import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from csgpt.csg import XPlane
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.shapes import box
from csgpt.csg.surfaces import Plane, YPlane, ZPlane
from csgpt.examples import EXAMPLES
from csgpt.script import canonical_script, format_number, read_completion, read_script, write_pair, write_script
from csgpt.script.writer import canonical_cell, canonical_surface

GOLDEN = Path(__file__).parent / "golden"
EXAMPLE_SCRIPTS = Path(__file__).parents[2] / "examples"


def test_writer_matches_the_golden_files():
    assert write_script(EXAMPLES["boss_plate"]().cells) == (GOLDEN / "boss_plate.py").read_text()
    cells = EXAMPLES["manifold"]().cells
    pair = write_pair(cells[:1], cells[1:], text="boss on top and a side port")
    assert pair == ((GOLDEN / "manifold_input.py").read_text(), (GOLDEN / "manifold_output.py").read_text())
    cells = EXAMPLES["pillar_block"]().cells
    assert write_pair(cells[:4], cells[4:]) == (
        (GOLDEN / "pillar_block_input.py").read_text(),
        (GOLDEN / "pillar_block_output.py").read_text(),
    )
    cells = EXAMPLES["chamfered_block"]().cells
    assert write_pair(cells[:1], cells[1:], text="wedge on top") == (
        (GOLDEN / "chamfered_block_input.py").read_text(),
        (GOLDEN / "chamfered_block_output.py").read_text(),
    )


def test_canonical_script_is_the_written_text_read_back():
    cells = EXAMPLES["boss_plate"]().cells
    reuse = (cells[0].surfaces[0],)
    script, text = canonical_script(cells, reuse, "<again>")
    assert text == write_script(cells, reuse)
    assert script == read_script(text, "<again>")
    assert script.reuse == (script.names["S1"],)


def test_general_planes_are_written_in_canonical_form():
    """GEOUNED's planes come with any length and either sign of normal; the script has one form."""
    cell = Cell(
        box((0, 0, 0), (10, 10, 10)).halfspaces
        + (
            Halfspace(Plane(-2.0, 0.0, -2.0, -24.0), 1),  # x + z < 12, normal turned and scaled
            Halfspace(Plane(0.0, 0.823474, 0.567354, 5.0), -1),  # unit to 6 decimals: kept as it is
            Halfspace(Plane(0.0, -3.0, 0.0, -3.0), -1),  # y > 1: the plane across y
            Halfspace(Plane(3.0, 4.0, 0.0, 25.0), -1),  # exact decimals once normalised
        )
    )
    assert write_script([cell]) == (GOLDEN / "tilted_planes.py").read_text()


def test_canonical_planes():
    assert canonical_surface(Plane(-2, 0, 2, 4)) == (Plane(0.707107, 0.0, -0.707107, -1.414214), -1)
    assert canonical_surface(Plane(-3, 0, 0, 6)) == (XPlane(-2.0), -1)
    assert canonical_surface(Plane(0, 0, 0.5, 1)) == (ZPlane(2.0), 1)
    assert canonical_surface(Plane(0.0, 0.6, 0.8, -0.0)) == (Plane(0.0, 0.6, 0.8, 0.0), 1)
    assert canonical_surface(YPlane(3.0)) == (YPlane(3.0), 1)
    written = Plane(0.707107, 0.0, 0.707107, 72.91968)  # read back from a script: already canonical
    assert canonical_surface(written) == (written, 1)
    for bad in (Plane(0, 0, 0, 1), Plane(math.nan, 0, 1, 1), Plane(1, 0, 1, math.inf)):
        with pytest.raises(ValueError, match="direction"):
            canonical_surface(bad)


def test_one_plane_written_with_two_normals_is_one_surface():
    lower = Cell(box((0, 0, 0), (10, 10, 10)).halfspaces + (Halfspace(Plane(1, 0, 1, 10), -1),))
    upper = Cell(box((0, 0, 0), (10, 10, 10)).halfspaces + (Halfspace(Plane(-1, 0, -1, -10), -1),))
    source, output = write_pair([lower], [upper])
    assert source.startswith("# reuse: S1 S2 S3 S4 S5 S6 S7\n")
    assert output == "C2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6 & +S7)\n"
    assert read_completion(output, read_script(source)).cells == (canonical_cell(upper),)


unit = st.floats(-1.0, 1.0, allow_nan=False).filter(lambda x: abs(x) > 1e-3)


@settings(max_examples=200, deadline=None)
@given(
    normal=st.tuples(unit, unit, unit | st.just(0.0)),
    scale=st.sampled_from([1e-3, 0.5, 1.0, 7.0, 300.0]),
    d=st.floats(-50.0, 50.0, allow_nan=False),
    sense=st.sampled_from([-1, 1]),
)
def test_tilted_planes_round_trip(normal, scale, d, sense):
    plane = Plane(*(scale * n for n in normal), scale * d)
    cell = Cell(box((-60, -60, -60), (60, 60, 60)).halfspaces + (Halfspace(plane, sense),))
    text = write_script([cell])
    back = read_script(text).cells
    assert back == (canonical_cell(cell),)
    assert write_script(back) == text  # written, read and written again: the same bytes
    written = [s for s in back[0].surfaces if s not in cell.surfaces]
    assert len(written) == 1
    s = written[0]
    if isinstance(s, Plane):
        assert abs(math.hypot(s.a, s.b, s.c) - 1.0) < 1e-6
        assert next(v for v in (s.a, s.b, s.c) if v != 0.0) > 0.0
    # the same side of the same plane: points well away from it agree
    points = np.random.default_rng(0).uniform(-60, 60, size=(500, 3))
    length = math.hypot(*normal)
    away = np.abs(points @ np.array(normal) / length - d / length) > 1e-3
    assert (cell.contains(points) == back[0].contains(points))[away].all()


@pytest.mark.parametrize("stem", ["manifold", "pillar_block", "chamfered_block"])
def test_golden_pairs_round_trip(stem):
    input_text = (GOLDEN / f"{stem}_input.py").read_text()
    output_text = (GOLDEN / f"{stem}_output.py").read_text()
    script = read_script(input_text)
    completion = read_completion(output_text, script)
    assert write_pair(script.cells, completion.cells, script.text) == (input_text, output_text)
    assert script.reuse == tuple(
        s for s in script.names.values() if s in {s for c in completion.cells for s in c.surfaces}
    )
    # Input followed by output is itself a full script of the whole part.
    whole = read_script(input_text + output_text)
    assert whole.cells == script.cells + completion.cells


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_every_example_round_trips_and_is_in_sync(name):
    cells = EXAMPLES[name]().cells
    text = write_script(cells)
    assert read_script(text).cells == cells
    assert write_script(read_script(text).cells) == text
    assert (EXAMPLE_SCRIPTS / f"{name}.py").read_text() == text, "run: csgpt example NAME -o examples/NAME.py"


def test_number_format():
    assert [format_number(x) for x in (40, 12.5, -3.25, -0.0, 1e-7, 2 / 3, 123456.0)] == [
        "40.0",
        "12.5",
        "-3.25",
        "0.0",
        "0.0",
        "0.666667",
        "123456.0",
    ]


def test_text_must_be_one_line():
    with pytest.raises(ValueError, match="one line"):
        write_script(EXAMPLES["boss_plate"]().cells, text="two\nlines")
    with pytest.raises(ValueError, match="not used"):
        write_script(EXAMPLES["boss_plate"]().cells, reuse=[XPlane(123.0)])
