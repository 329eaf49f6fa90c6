from pathlib import Path

import pytest

from csgpt.errors import ScriptError
from csgpt.script import Limits, read_completion, read_script, read_script_file

HOSTILE = Path(__file__).parents[2] / "examples" / "hostile"
GOOD = "import openmc\nS1 = openmc.XPlane(x0=0.0)\nS2 = openmc.XPlane(x0=5.0)\nC1 = openmc.Cell(region=+S1 & -S2)\n"

REFUSED = [
    ("import os\n", 1, 1, "only 'import openmc'"),
    ("import openmc as o\n", 1, 1, "only 'import openmc'"),
    ("from openmc import XPlane\n", 1, 1, "unexpected importfrom"),
    ("import openmc\nS1 = openmc.XPlane(x0=().__class__)\n", 2, 23, "must be a number"),
    ("import openmc\nS1 = openmc.XPlane(x0=eval('1'))\n", 2, 23, "must be a number"),
    ("import openmc\nS1 = openmc.XPlane(1.0)\n", 2, 20, "by keyword"),
    ("import openmc\nS1 = openmc.XPlane(y0=1.0)\n", 2, 23, "takes x0, not y0"),
    ("import openmc\nS1 = openmc.XPlane(x0=1e300)\n", 2, 23, "out of range"),
    ("import openmc\nS1 = openmc.XPlane(x0=True)\n", 2, 23, "must be a number"),
    ("import openmc\nS1 = openmc.ZCylinder(x0=0.0, y0=0.0, r=-1.0)\n", 2, 6, "radius must be positive"),
    ("import openmc\nS1 = openmc.Sphere(r=1.0)\n", 2, 6, "openmc.Sphere is not allowed"),
    ("import openmc\nS1 = os.system('x')\n", 2, 6, "expected a call openmc"),
    ("import openmc\nfor i in range(3):\n    pass\n", 2, 1, "unexpected for statement"),
    ("import openmc\nx = 1\n", 2, 5, "expected a call"),
    ("import openmc\nS1 = openmc.XPlane(x0=0.0)\nS1 = openmc.XPlane(x0=1.0)\n", 3, 1, "defined twice"),
    ("import openmc\nfoo = openmc.XPlane(x0=0.0)\n", 2, 1, "must be named S<n>"),
    ("import openmc\nS1 = openmc.XPlane(x0=0.0)\nC1 = openmc.Cell(region=+S1 & -S2)\n", 3, 32, "S2 is not defined"),
    ("import openmc\nS1 = openmc.XPlane(x0=0.0)\nC1 = openmc.Cell(region=+S1 | -S1)\n", 3, 25, "intersection"),
    ("import openmc\nS1 = openmc.XPlane(x0=0.0)\nC1 = openmc.Cell(region=~S1)\n", 3, 25, "intersection"),
    ("import openmc\nS1 = openmc.XPlane(x0=0.0)\nC1 = openmc.Cell(region=+S1, fill=None)\n", 3, 6, "exactly one"),
    ("import openmc\nS1 = openmc.XPlane(x0=0.0\n", 2, 19, "syntax error"),
    ("import openmc\n", 1, 1, "defines no cell"),
    ("# reuse: S7\n" + GOOD, 1, 10, "reuse surface S7 is not defined"),
    ("# reuse: C1\n" + GOOD, 1, 10, "not a surface"),
    ("\x00", 1, 1, ""),
]


@pytest.mark.parametrize(("text", "line", "column", "reason"), REFUSED)
def test_refused_with_line_and_column(text, line, column, reason):
    with pytest.raises(ScriptError) as info:
        read_script(text, source="bad.py")
    assert (info.value.line, info.value.column) == (line, column), str(info.value)
    assert reason in info.value.reason
    assert str(info.value).startswith(f"bad.py:{line}:{column}: ")
    assert "\n" not in str(info.value)


def test_limits():
    many = "import openmc\n" + "".join(f"S{i} = openmc.XPlane(x0={i}.0)\n" for i in range(1, 12))
    with pytest.raises(ScriptError, match="more than 10 surfaces"):
        read_script(many, limits=Limits(max_surfaces=10))
    with pytest.raises(ScriptError, match="characters"):
        read_script(GOOD * 1000, limits=Limits(max_chars=1000))
    wide = "import openmc\nS1 = openmc.XPlane(x0=0.0)\nC1 = openmc.Cell(region=" + " & ".join(["+S1"] * 100) + ")\n"
    with pytest.raises(ScriptError, match="at most 64 half-spaces"):
        read_script(wide)


def test_a_very_long_region_does_not_blow_the_stack():
    deep = "import openmc\nS1 = openmc.XPlane(x0=0.0)\nC1 = openmc.Cell(region=" + " & ".join(["+S1"] * 20000) + ")\n"
    with pytest.raises(ScriptError):
        read_script(deep, limits=Limits(max_halfspaces_per_cell=64))


def test_completion_context():
    script = read_script(GOOD)
    completion = read_completion("S3 = openmc.XPlane(x0=9.0)\nC2 = openmc.Cell(region=+S2 & -S3)\n", script)
    assert len(completion.cells) == 1 and completion.cells[0].halfspaces[0].surface == script.names["S2"]
    with pytest.raises(ScriptError, match="S2 is defined twice"):
        read_completion("S2 = openmc.XPlane(x0=9.0)\n", script)
    with pytest.raises(ScriptError, match="C1 is defined twice"):
        read_completion("C1 = openmc.Cell(region=+S2)\n", script)
    with pytest.raises(ScriptError, match="must not import"):
        read_completion("import openmc\n", script)


def test_header_lines():
    script = read_script("# reuse: S2 S1\n# text: plate with a hole\n" + GOOD)
    assert script.reuse == (script.names["S2"], script.names["S1"]) and script.text == "plate with a hole"


@pytest.mark.parametrize("path", sorted(HOSTILE.glob("*.py")), ids=lambda p: p.name)
def test_hostile_examples_are_refused(path, tmp_path):
    with pytest.raises(ScriptError) as info:
        read_script_file(path)
    assert str(info.value).startswith(f"{path}:{info.value.line}:{info.value.column}: ")


def test_unreadable_file(tmp_path):
    with pytest.raises(ScriptError, match="cannot read"):
        read_script_file(tmp_path / "missing.py")
    (tmp_path / "latin1.py").write_bytes(b"# \xff\n")
    with pytest.raises(ScriptError, match="cannot read"):
        read_script_file(tmp_path / "latin1.py")
