"""The metrics of one completion: hand-made completions of the paper's boss-on-plate pair, each
with the values it must get."""

import sys

import pytest

from csgpt.errors import ScriptError
from csgpt.evaluate import BOOLEAN_METRICS, pair_metrics
from csgpt.examples import EXAMPLES
from csgpt.script.writer import write_pair

PLATE, BOSS = EXAMPLES["boss_plate"]().cells
INPUT, TRUTH = write_pair([PLATE], [BOSS])
# INPUT: S1..S6 bound the 40 x 20 x 10 plate C1 (S6 is z = 10, on the reuse line);
# TRUTH: S7 = ZCylinder(x0=20, y0=10, r=6), S8 = ZPlane(z0=25), C2 = -S7 & +S6 & -S8.
CYLINDER = "S7 = openmc.ZCylinder(x0=20.0, y0=10.0, r={r})\n"
ALL_TRUE = dict.fromkeys(BOOLEAN_METRICS, True)


def metrics(generated, **kwargs):
    return pair_metrics(INPUT, TRUTH, generated, **kwargs)


def booleans(record):
    return {k: record[k] for k in BOOLEAN_METRICS}


def test_the_pair_is_the_papers_figure_3():
    assert INPUT.startswith("# reuse: S6\nimport openmc\n")
    truth = CYLINDER.format(r=6.0) + "S8 = openmc.ZPlane(z0=25.0)\nC2 = openmc.Cell(region=-S7 & +S6 & -S8)\n"
    assert truth == TRUTH


def test_the_ground_truth_itself_gets_everything():
    record = metrics(TRUTH)
    assert booleans(record) == ALL_TRUE
    assert record["iou"] == pytest.approx(1.0, abs=1e-12)
    assert record["cells_bounded_nonempty"] == 1.0 and record["bounded_nonempty_cells"] == 1
    assert (record["generated_cells"], record["truth_cells"], record["input_cells"]) == (1, 1, 1)
    assert record["error"] is None and record["notes"] == [] and record["checked_by"] == "core"
    assert record["text_following"] is None  # neither a text line nor a text


def test_other_names_and_definition_order_are_the_same_structure():
    renamed = "S12 = openmc.ZPlane(z0=25.0)\nS9 = openmc.ZCylinder(x0=20.0, y0=10.0, r=6.0)\n"
    renamed += "C7 = openmc.Cell(region=-S9 & +S6 & -S12)\n"
    record = metrics(renamed)
    assert booleans(record) == ALL_TRUE
    assert record["iou"] == pytest.approx(1.0, abs=1e-12)


def test_a_new_surface_equal_to_an_input_surface_is_that_surface():
    copy = CYLINDER.format(r=6.0) + "S8 = openmc.ZPlane(z0=25.0)\nS9 = openmc.ZPlane(z0=10.0)\n"
    copy += "C2 = openmc.Cell(region=-S7 & +S9 & -S8)\n"
    assert booleans(metrics(copy)) == ALL_TRUE


def test_another_order_of_half_spaces_is_another_structure():
    record = metrics(CYLINDER.format(r=6.0) + "S8 = openmc.ZPlane(z0=25.0)\nC2 = openmc.Cell(region=+S6 & -S7 & -S8)\n")
    assert booleans(record) == {**ALL_TRUE, "same_structure": False, "same_parameters": False}
    assert record["iou"] == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize(("r", "same"), [(6.005, True), (5.995, True), (6.02, False), (5.0, False)])
def test_a_wrong_radius_keeps_the_structure(r, same):
    record = metrics(CYLINDER.format(r=r) + "S8 = openmc.ZPlane(z0=25.0)\nC2 = openmc.Cell(region=-S7 & +S6 & -S8)\n")
    assert booleans(record) == {**ALL_TRUE, "same_parameters": same}
    # Coaxial cylinders of one height: IoU is the ratio of the squared radii.
    assert record["iou"] == pytest.approx(min(r, 6.0) ** 2 / max(r, 6.0) ** 2, rel=1e-9)


def test_a_cell_that_overlaps_the_input():
    sunk = CYLINDER.format(r=6.0) + "S8 = openmc.ZPlane(z0=5.0)\nS9 = openmc.ZPlane(z0=25.0)\n"
    sunk += "C2 = openmc.Cell(region=-S7 & +S8 & -S9)\n"
    record = metrics(sunk)
    assert booleans(record) == {
        "syntax": True,
        "connected": True,
        "no_overlap": False,
        "syntax_logic": False,
        "surfaces_used": False,
        "same_cell_count": True,
        "same_structure": False,
        "same_parameters": False,
    }
    assert record["iou"] == pytest.approx(15 / 20, rel=1e-9)  # the same boss, 5 mm longer


def test_a_floating_cell_is_disconnected():
    floating = CYLINDER.format(r=6.0) + "S8 = openmc.ZPlane(z0=30.0)\nS9 = openmc.ZPlane(z0=40.0)\n"
    floating += "C2 = openmc.Cell(region=-S7 & +S8 & -S9)\n"
    record = metrics(floating)
    assert booleans(record) == {
        **dict.fromkeys(BOOLEAN_METRICS, False),
        "syntax": True,
        "no_overlap": True,
        "same_cell_count": True,
    }
    assert record["iou"] == 0.0


def test_a_cell_on_the_side_that_misses_the_reuse_surface():
    # A 10 x 20 x 5 block against the plate's x = 40 face: attached, but not on S6.
    side = "S7 = openmc.XPlane(x0=50.0)\nS8 = openmc.ZPlane(z0=5.0)\n"
    side += "C2 = openmc.Cell(region=+S2 & -S7 & +S3 & -S4 & +S5 & -S8)\n"
    record = metrics(side)
    assert booleans(record) == {
        **ALL_TRUE,
        "surfaces_used": False,
        "same_structure": False,
        "same_parameters": False,
    }
    assert record["iou"] == 0.0


def test_an_unbounded_cell_has_iou_zero_and_counts_against_the_cell_share():
    record = metrics(CYLINDER.format(r=6.0) + "C2 = openmc.Cell(region=-S7 & +S6)\n")
    assert booleans(record) == {**ALL_TRUE, "same_structure": False, "same_parameters": False}
    assert record["iou"] == 0.0 and record["notes"] == ["iou: a completion cell is unbounded"]
    assert record["cells_bounded_nonempty"] == 0.0 and record["bounded_nonempty_cells"] == 0


def test_completion_cells_that_overlap_each_other_still_get_an_exact_iou():
    # The boss as two cells, z 10..20 and z 15..25: their union is the boss.
    halves = CYLINDER.format(r=6.0) + "S8 = openmc.ZPlane(z0=20.0)\nS9 = openmc.ZPlane(z0=15.0)\n"
    halves += "S10 = openmc.ZPlane(z0=25.0)\nC2 = openmc.Cell(region=-S7 & +S6 & -S8)\n"
    halves += "C3 = openmc.Cell(region=-S7 & +S9 & -S10)\n"
    record = metrics(halves)
    assert booleans(record) == {
        **ALL_TRUE,
        "no_overlap": False,
        "syntax_logic": False,
        "same_cell_count": False,
        "same_structure": False,
        "same_parameters": False,
    }
    assert record["iou"] == pytest.approx(1.0, rel=1e-9)
    assert record["generated_cells"] == 2 and record["cells_bounded_nonempty"] == 1.0


FAILED = dict.fromkeys(BOOLEAN_METRICS, False)


@pytest.mark.parametrize(
    ("generated", "error"),
    [
        (None, "no completion"),
        ("C2 = openmc.Cell(region=-S7 &\n", "<completion>:1:"),
        ("C2 = openmc.Cell(region=-S99 & +S6)\n", "<completion>:1:26: surface S99 is not defined"),
        ("S7 = openmc.ZPlane(z0=1.0)\nC2 = openmc.Cell(region=-S7 & +S9)\nS9 = openmc.ZPlane(z0=2.0)\n", "S9 is not"),
        ("import os\nC2 = openmc.Cell(region=+S6)\n", "<completion>:1:1: a completion must not import anything"),
        ("S6 = openmc.ZPlane(z0=12.0)\nC2 = openmc.Cell(region=+S6)\n", "surface S6 is defined twice"),
        ("S7 = openmc.ZPlane(z0=__import__('os').getpid())\n", "ZPlane z0 must be a number"),
        ("", "the completion defines no cell"),
    ],
)
def test_a_completion_that_does_not_read_fails_everything(generated, error):
    record = metrics(generated)
    assert booleans(record) == FAILED
    assert error in record["error"]
    assert record["iou"] is None and record["cells_bounded_nonempty"] is None and record["generated_cells"] is None
    assert (record["truth_cells"], record["input_cells"], record["bounded_nonempty_cells"]) == (1, 1, 0)


def test_a_broken_ground_truth_is_raised_not_scored():
    with pytest.raises(ScriptError, match="<truth>"):
        pair_metrics(INPUT, "C2 = openmc.Cell(region=-S42)\n", TRUTH)


def test_several_cells_in_another_order():
    cells = EXAMPLES["pillar_block"]().cells
    given, truth = write_pair(cells[:5], cells[5:])
    _, reversed_truth = write_pair(cells[:5], cells[:4:-1])
    record = pair_metrics(given, truth, reversed_truth)
    assert booleans(record) == {**ALL_TRUE, "same_structure": False, "same_parameters": False}
    assert record["iou"] == pytest.approx(1.0, rel=1e-9)
    assert (record["generated_cells"], record["truth_cells"], record["input_cells"]) == (5, 5, 5)
    assert booleans(pair_metrics(given, truth, truth)) == ALL_TRUE


def test_the_text_line_is_followed_when_there_is_one():
    given, truth = write_pair([PLATE], [BOSS], text="cylindrical boss on top")
    record = pair_metrics(given, truth, truth)
    assert record["text_following"]["score"] == 1.0
    record = pair_metrics(given, truth, truth, text="2 cylindrical bosses on top")
    assert record["text_following"]["score"] == 0.5
    assert record["text_following"]["missing"] == ["2 x cylindrical boss", "2 pieces in all"]
    assert pair_metrics(given, truth, "C2 = oops")["text_following"]["score"] == 0.0


# A tilted plane x + y = 30 cuts the boss: the core checks it as it does axis planes.
SLANTED = CYLINDER.format(r=6.0) + "S8 = openmc.ZPlane(z0=25.0)\nS9 = openmc.Plane(a=1.0, b=1.0, c=0.0, d=30.0)\n"
SLANTED += "C2 = openmc.Cell(region=-S7 & +S6 & -S8 & -S9)\n"


def test_tilted_planes_are_checked_by_the_core_without_the_cad_kernel(monkeypatch):
    monkeypatch.setitem(sys.modules, "csgpt.cad.solids", None)
    record = metrics(SLANTED)
    assert record["checked_by"] == "core"
    assert booleans(record) == {**ALL_TRUE, "same_structure": False, "same_parameters": False}
    # The plane passes through the boss's axis (20 + 10 = 30): half the boss is kept.
    assert record["iou"] == pytest.approx(0.5, abs=1e-9)


# A cylinder along no axis: only the CAD kernel could judge it, and it builds none.
OBLIQUE = CYLINDER.format(r=6.0) + "S8 = openmc.ZPlane(z0=25.0)\n"
OBLIQUE += "S9 = openmc.Cylinder(x0=20.0, y0=10.0, z0=0.0, r=4.0, dx=1.0, dy=1.0, dz=0.0)\n"
OBLIQUE += "C2 = openmc.Cell(region=-S7 & +S6 & -S8 & +S9)\n"


def test_cylinders_along_no_axis_leave_the_geometry_unknown_with_a_reason():
    record = metrics(OBLIQUE)
    assert (record["connected"], record["no_overlap"], record["syntax_logic"]) == (None, None, None)
    assert record["syntax"] is True and record["iou"] is None
    assert record["notes"] and all("Cylinder" in n for n in record["notes"])
