from csgpt.complete import CHECKS, judge
from csgpt.examples import EXAMPLES
from csgpt.script import read_script
from csgpt.script.writer import write_pair
from tests.helpers import PLATE


def boss_plate():
    """The boss plate cut after its plate: input C1, and the true completion."""
    cells = EXAMPLES["boss_plate"]().cells
    source, output = write_pair(cells[:1], cells[1:])
    return read_script(source), output


def test_the_true_completion_passes_every_check():
    source, output = boss_plate()
    verdict = judge(output, source, source.reuse)
    assert verdict.passed and verdict.problems == ()
    assert verdict.checks == dict.fromkeys(CHECKS, True)
    assert len(verdict.script.cells) == len(EXAMPLES["boss_plate"]().cells) - 1


def test_each_failure_is_named():
    source, output = boss_plate()
    n = len(source.names)
    cases = {
        "overlap_free": f"C2 = openmc.Cell(region={source_region(source)})\n",
        "connected": (
            f"S{n + 1} = openmc.ZPlane(z0=500.0)\nS{n + 2} = openmc.ZPlane(z0=510.0)\n"
            f"C2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S{n + 1} & -S{n + 2})\n"
        ),
        "cells_valid": f"S{n + 1} = openmc.ZPlane(z0=500.0)\nC2 = openmc.Cell(region=+S{n + 1})\n",
    }
    for check, text in cases.items():
        verdict = judge(text, source, ())
        assert not verdict.passed and verdict.checks[check] is False, (check, verdict)
        assert verdict.problems
    unused = judge(output, source, (*source.reuse, source.names["S5"]))
    assert unused.checks["reuse_used"] is False and "S5" in unused.problems[0]


def source_region(source):
    names = {s: n for n, s in source.names.items()}
    return " & ".join(f"{'+' if h.sense > 0 else '-'}{names[h.surface]}" for h in source.cells[0].halfspaces)


def test_malformed_and_unfinished_text_fail_to_parse():
    source, output = boss_plate()
    for text in ("import os\n", "C2 = openmc.Cell(region=+S99)\n", "S1 = openmc.XPlane(x0=1.0)\n", ""):
        verdict = judge(text, source, ())
        assert verdict.checks == {"parses": False} and verdict.script is None
        assert verdict.problems[0].startswith("it does not parse")
    unfinished = judge(output, source, (), finished=False)
    assert not unfinished.passed and "token limit" in unfinished.problems[0]


def test_each_cell_is_judged_as_it_would_be_in_the_whole_part():
    from csgpt.complete.verdict import cell_fault
    from csgpt.script import read_completion

    source, output = boss_plate()
    cells = read_completion(output, source).cells
    before = source.cells
    for cell in cells:  # the true completion: every cell follows the ones before it
        assert cell_fault(cell, before) is None
        before = before + (cell,)
    n = len(source.names)
    faults = {
        "overlap": f"C2 = openmc.Cell(region={source_region(source)})\n",
        "apart": (
            f"S{n + 1} = openmc.ZPlane(z0=500.0)\nS{n + 2} = openmc.ZPlane(z0=510.0)\n"
            f"C2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S{n + 1} & -S{n + 2})\n"
        ),
        "unbounded": f"S{n + 1} = openmc.ZPlane(z0=500.0)\nC2 = openmc.Cell(region=+S{n + 1})\n",
        "empty": "C2 = openmc.Cell(region=+S1 & -S1)\n",
    }
    for kind, text in faults.items():
        fault = cell_fault(read_completion(text, source).cells[0], source.cells)
        assert fault is not None and fault.kind == kind and str(fault)
    assert cell_fault(read_completion(faults["overlap"], source).cells[0], source.cells).overlaps == (0,)


def test_a_cell_too_costly_to_judge_is_an_error_the_completion_can_count():
    import pytest

    from csgpt.complete.verdict import cell_fault
    from csgpt.csg.shapes import box
    from csgpt.csg.work import WorkLimitError
    from tests.csg.test_work import crossed_holes

    with pytest.raises(WorkLimitError, match="cell C1 has 33 cylinders"):
        cell_fault(crossed_holes(11), [box((0, 0, -5), (20, 20, 0))])


def test_a_completion_built_on_the_faces_may_not_take_the_input_side_of_one():
    from csgpt.script.reuse import input_sides

    plate = read_script(PLATE)
    closed = input_sides(plate.cells, plate.reuse)  # S6, z = 5, the plate's top: the plate is below it
    beside = "S7 = openmc.XPlane(x0=20.0)\nC2 = openmc.Cell(region=+S2 & -S7 & +S3 & -S4 & +S5 & -S6)\n"
    on_top = "S7 = openmc.ZPlane(z0=9.0)\nC2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S6 & -S7)\n"
    assert judge(beside, plate, plate.reuse).passed  # beside the plate under z = 5: sound, and S6 is used
    verdict = judge(beside, plate, plate.reuse, closed=closed)
    assert not verdict.passed and verdict.checks["reuse_used"] is False
    assert verdict.problems == ("it is built beside the faces, not on them: C2 takes -S6, the input's side",)
    assert judge(on_top, plate, plate.reuse, closed=closed).passed
    under = on_top + "S8 = openmc.XPlane(x0=20.0)\nC3 = openmc.Cell(region=+S2 & -S8 & +S3 & -S4 & +S5 & -S7)\n"
    assert judge(under, plate, plate.reuse).passed  # a step beside the plate, from its foot to above the top
    verdict = judge(under, plate, plate.reuse, closed=closed)
    assert not verdict.passed and verdict.checks["reuse_used"] is False
    assert verdict.problems == ("it is built under the faces, not on them: C3 has 500 mm^3 on the input's side (-S6)",)


def test_a_cell_of_infinite_volume_is_unbounded_whatever_the_kernel_says_of_its_bounds():
    import math

    from csgpt.complete.verdict import _fault, _sound

    assert str(_fault(True, math.inf, (), True)) == "the cell is unbounded"
    assert not _sound(True, math.inf) and not _sound(True, 0.0) and _sound(True, 1.0) and not _sound(False, 1.0)
