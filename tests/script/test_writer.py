from pathlib import Path

import pytest

from csgpt.csg import XPlane
from csgpt.examples import EXAMPLES
from csgpt.script import format_number, read_completion, read_script, write_pair, write_script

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


@pytest.mark.parametrize("stem", ["manifold", "pillar_block"])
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
