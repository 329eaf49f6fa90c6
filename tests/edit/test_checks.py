from csgpt.dataset.edits import kept_cells, training_columns
from csgpt.edit.checks import judge_edit, score_edit
from csgpt.evaluate.edits import summarize_edits
from csgpt.script import read_script, write_script
from tests.dataset.test_edits import BLOCK

BEFORE = read_script(BLOCK.format(top=5.0, r=2.0))
AFTER = read_script(BLOCK.format(top=5.0, r=3.0))  # the boss widened: the plate's cell kept


def _row():
    cols = training_columns(BEFORE.cells, AFTER.cells, kept_cells(BEFORE.cells, AFTER.cells), "widen the boss")
    return {"before": write_script(BEFORE.cells), "after": write_script(AFTER.cells), "kept": ["C1"], **cols}


def test_the_target_answer_passes_and_scores_exact():
    row = _row()
    verdict = judge_edit(row["output"], BEFORE)
    assert verdict.passed, verdict.problems
    score = score_edit(verdict.answer.cells, row)
    assert (score.exact, score.kept, score.to_keep, score.damaged) == (True, 1, 1, ())


def test_unsound_answers_fail_the_checks():
    cases = {
        "# remove: none\n": "changes",
        "# remove: C2\nC3 = openmc.Cell(region=-S7 & +S6 & -S8)\n": "changes",  # the boss again, as it was
        "# remove: C1 C2\n": "cells_valid",  # nothing left
        "# remove: C1\n": None,  # a boss alone is a valid part: it passes, and the score shows the damage
        "# remove: C2\nS9 = openmc.ZCylinder(x0=5.0, y0=5.0, r=3.0)\nC3 = openmc.Cell(region=-S9 & +S5 & -S8)\n": (
            "overlap_free"
        ),
        "# remove: C2\nS9 = openmc.ZPlane(z0=30.0)\nS10 = openmc.ZPlane(z0=40.0)\n"
        "C3 = openmc.Cell(region=-S7 & +S9 & -S10)\n": "connected",
        "# remove: C9\n": "parses",
    }
    for text, failing in cases.items():
        verdict = judge_edit(text, BEFORE)
        if failing is None:
            assert verdict.passed
        else:
            assert not verdict.passed and verdict.checks.get(failing) is False, (text, verdict)


def test_an_edit_that_damages_a_feature_the_instruction_does_not_name_is_caught_and_counted():
    row = _row()
    # Widens the boss as asked, but also rebuilds the plate 1 mm thinner: the plate's cell is not kept.
    damaging = (
        "# remove: C1 C2\nS9 = openmc.ZPlane(z0=4.0)\nC3 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S9)\n"
        "S10 = openmc.ZCylinder(x0=5.0, y0=5.0, r=3.0)\nC4 = openmc.Cell(region=-S10 & +S9 & -S8)\n"
    )
    verdict = judge_edit(damaging, BEFORE)
    assert verdict.passed, verdict.problems  # a sound part: only the score can tell
    score = score_edit(verdict.answer.cells, row)
    assert (score.exact, score.kept, score.damaged) == (False, 0, ("C1",))
    good = score_edit(judge_edit(row["output"], BEFORE).answer.cells, row)
    records = [
        {"family": "f", "kind": "k", "valid": True, "exact": s.exact, "kept": s.kept, "to_keep": s.to_keep,
         "damaged": list(s.damaged), "seconds": 1.0, "answer": answer, "target": row["output"]}
        for s, answer in ((score, damaging), (good, row["output"]))
    ]  # fmt: skip
    summary = summarize_edits(records)
    assert (summary["damaged"], summary["kept"], summary["exact"]) == (1, 0.5, 0.5)
    # the target is a change: the damaging answer removed and rebuilt cells, the good one named the boss's surface
    assert summary["changes"] == {"edits": 2, "surfaces_named": 1, "exact": 1}
    assert score_edit(None, row).damaged == ("C1",)  # no answer keeps nothing


def test_change_answers_are_checked_and_scored_like_the_others():
    row = _row()
    assert row["output"] == "# change: S7\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0 + 1.0)\n"  # only a radius moves
    cases = {
        "# change: S7\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0)\n": "changes",  # every number as it was
        "# change: S6\nS6 = openmc.ZPlane(z0=5.0 + 20.0)\n": "cells_valid",  # the plate's top past the boss's
        "# change: S7\nS7 = openmc.ZCylinder(x0=5.0 + 9.0, y0=5.0, r=2.0 + 1.0)\n": "connected",  # off the plate
        "# change: S7 S7\n": "parses",
    }
    for text, failing in cases.items():
        verdict = judge_edit(text, BEFORE)
        assert not verdict.passed and verdict.checks.get(failing) is False, (text, verdict)
    assert judge_edit("# change: S7\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0)\n", BEFORE).problems == (
        "it gives the surfaces it changes their old numbers",
    )
    # The boss widened as asked, and the plate 1 mm thinner, which nobody asked: the plate's cell is damage.
    damaging = judge_edit(
        "# change: S6 S7\nS6 = openmc.ZPlane(z0=5.0 - 1.0)\nS7 = openmc.ZCylinder(x0=5.0, y0=5.0, r=2.0 + 1.0)\n",
        BEFORE,
    )
    assert damaging.passed, damaging.problems
    score = score_edit(damaging.answer.cells, row)
    assert (score.exact, score.kept, score.damaged) == (False, 0, ("C1",))
    exact = score_edit(judge_edit(row["output"], BEFORE).answer.cells, row)
    assert (exact.exact, exact.kept, exact.damaged) == (True, 1, ())
