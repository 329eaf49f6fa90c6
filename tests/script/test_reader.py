from pathlib import Path

import pytest

from csgpt.errors import ScriptError
from csgpt.script import Limits, read_completion, read_completion_file, read_script, read_script_file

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


def test_a_part_of_hundreds_of_cells_is_read_as_a_real_part_has_them():
    """Some of KiCad's and ABC's parts have more than 100 of GEOUNED's cells: a grid of 20 x 20 blocks."""
    from csgpt.csg.shapes import box
    from csgpt.script import write_script

    blocks = [box((x, y, 0), (x + 1, y + 1, 1)) for x in range(20) for y in range(20)]
    text = write_script(blocks)
    assert len(read_script(text).cells) == 400
    with pytest.raises(ScriptError, match="more than 400 cells"):
        read_script(write_script([*blocks, box((20, 0, 0), (21, 1, 1))]))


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


def test_a_huge_integer_literal_is_out_of_range_and_not_echoed_whole():
    text = "import openmc\nS1 = openmc.XPlane(x0=" + "9" * 400 + ")\nC1 = openmc.Cell(region=+S1)\n"
    with pytest.raises(ScriptError, match="out of range") as info:
        read_script(text, source="big.py")
    assert (info.value.line, info.value.column) == (2, 23)
    assert "about 400 digits" in info.value.reason and len(str(info.value)) < 200


@pytest.mark.parametrize(
    "surface",
    ["openmc.Plane(a=1e-300, b=1e-300, c=0.0, d=0.0)", "openmc.Cylinder(r=1.0, dx=0.0, dy=0.0, dz=1e-9)"],
)
def test_a_direction_too_small_for_six_decimals_is_refused(surface):
    text = f"import openmc\nS1 = {surface}\nC1 = openmc.Cell(region=+S1)\n"
    with pytest.raises(ScriptError, match="direction too small") as info:
        read_script(text)
    assert (info.value.line, info.value.column) == (2, 6)


def test_a_byte_order_mark_is_allowed(tmp_path):
    path = tmp_path / "bom.py"
    path.write_bytes(b"\xef\xbb\xbf# reuse: S2\n" + GOOD.encode())
    script = read_script_file(path)
    assert script == read_script("# reuse: S2\n" + GOOD)
    assert script.reuse == (script.names["S2"],)
    assert read_script("\ufeff" + GOOD) == read_script(GOOD)
    context = read_script(GOOD)
    assert read_completion("\ufeffS3 = openmc.XPlane(x0=9.0)\nC2 = openmc.Cell(region=+S2 & -S3)\n", context).cells


@pytest.mark.parametrize(
    ("text", "line", "column"),
    [
        (GOOD.replace("S2 = ", "Ｓ２ = ", 1), 3, 1),  # Python would read it as S2
        (GOOD.replace("x0=5.0", "ｘ0=5.0"), 3, 20),
        (GOOD.replace("+S1 & -S2", "+S1 & -Ｓ2"), 4, 32),
        ("# reuse: Ｓ２\n" + GOOD, 1, 10),
    ],
)
def test_names_other_than_ascii_are_refused(text, line, column):
    with pytest.raises(ScriptError) as info:
        read_script(text)
    assert (info.value.line, info.value.column) == (line, column), str(info.value)


def test_comments_may_hold_other_characters():
    script = read_script("# text: Platte mit Bohrung ø5\n" + GOOD.replace("\nC1", "  # Fläche\nC1"))
    assert script.text == "Platte mit Bohrung ø5" and len(script.cells) == 1


def test_a_huge_name_is_not_echoed_whole():
    name = "S" + "1" * 1_000_000
    with pytest.raises(ScriptError, match="reuse surface") as info:
        read_script(f"# reuse: {name}\n" + GOOD, limits=Limits(max_chars=2_000_000))
    assert len(str(info.value)) < 200
    with pytest.raises(ScriptError, match="not defined") as info:
        read_script(GOOD.replace("-S2)", f"-{name})"), limits=Limits(max_chars=2_000_000))
    assert len(str(info.value)) < 200
    with pytest.raises(ScriptError, match="must be named S<n>") as info:
        read_script("import openmc\n" + "x" * 100_000 + " = openmc.XPlane(x0=0.0)\n")
    assert len(str(info.value)) < 200


def test_a_file_is_not_read_past_the_limits(tmp_path):
    big = tmp_path / "big.py"
    big.write_bytes(b"#" * 10_000)
    with pytest.raises(ScriptError, match="over 4003 bytes") as info:
        read_script_file(big, Limits(max_chars=1000))
    assert str(info.value).startswith(f"{big}:1:1: ")
    with pytest.raises(ScriptError, match="over"):
        read_script_file("/dev/zero", Limits(max_chars=1000))  # endless: read only up to the limit


def test_a_folder_or_text_other_than_utf8_says_so(tmp_path):
    with pytest.raises(ScriptError, match="is a folder"):
        read_script_file(tmp_path)
    (tmp_path / "latin1.py").write_bytes(b"import openmc\n# Fl\xe4che\n")
    with pytest.raises(ScriptError, match="not UTF-8") as info:
        read_script_file(tmp_path / "latin1.py")
    assert (info.value.line, info.value.column) == (2, 5)
    with pytest.raises(ScriptError, match="No such file") as info:
        read_completion_file(tmp_path / "missing.py", read_script(GOOD))
    assert str(info.value).startswith(f"{tmp_path / 'missing.py'}:1:1: cannot read the completion")
