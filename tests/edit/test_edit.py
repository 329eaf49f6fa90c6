"""csgpt.edit.edit and csgpt edit: what they refuse, before any model is loaded."""

import pytest

from csgpt.cli import main
from csgpt.edit import edit
from csgpt.errors import CsgptError

PLATE = "examples/simple/plate_with_hole.py"
OVERLAPPING = """import openmc
S1 = openmc.XPlane(x0=0.0)
S2 = openmc.XPlane(x0=10.0)
S3 = openmc.YPlane(y0=0.0)
S4 = openmc.YPlane(y0=10.0)
S5 = openmc.ZPlane(z0=0.0)
S6 = openmc.ZPlane(z0=10.0)
C1 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)
C2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)
"""


@pytest.mark.parametrize("instruction", ["", "  ", "make it\nthicker"])
def test_an_instruction_must_be_one_line_of_words(instruction):
    with pytest.raises(CsgptError, match="one line of words"):
        edit(PLATE, instruction, model="no/such/model")


def test_an_invalid_part_is_refused_saying_what_is_wrong():
    with pytest.raises(CsgptError, match="C1 and C2 overlap"):
        edit(OVERLAPPING, "make it thicker", model="no/such/model")


def test_a_missing_model_is_named():
    with pytest.raises(CsgptError, match="model folder no/such/model does not exist"):
        edit(PLATE, "make the hole wider", model="no/such/model")


def test_bad_settings_are_refused_before_the_part_is_read():
    with pytest.raises(CsgptError, match="num_candidates"):
        edit("no/such/part.py", "make it thicker", num_candidates=0)


def test_the_command_says_what_is_wrong(tmp_path, capsys):
    assert main(["edit", "no/such/part.py", "-i", "make it thicker", "-o", str(tmp_path)]) == 2
    assert "no such file" in capsys.readouterr().err


def test_a_part_too_large_for_the_model_is_refused_saying_so():
    pytest.importorskip("torch")
    planes = "\n".join(f"S{k + 5} = openmc.ZPlane(z0={k}.0)" for k in range(41))
    cells = "\n".join(
        f"C{k + 1} = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S{k + 5} & -S{k + 6})" for k in range(40)
    )
    stack = (
        "import openmc\nS1 = openmc.XPlane(x0=0.0)\nS2 = openmc.XPlane(x0=10.0)\nS3 = openmc.YPlane(y0=0.0)\n"
        f"S4 = openmc.YPlane(y0=10.0)\n{planes}\n{cells}\n"
    )  # 40 slabs stacked: a valid part, too long a prompt
    with pytest.raises(CsgptError, match="edits parts of up to about 14 cells, and this one has 40"):
        edit(stack, "make it thicker")
