"""The time limit of a completion, with the shipped models: it returns in time, and keeps what passed."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from csgpt.complete import complete, load_model
from csgpt.complete.budget import Deadline, Progress
from csgpt.complete.inputs import prompted_input, read_input, reuse_surfaces
from csgpt.complete.sampling import Sample
from csgpt.complete.stepwise import Grown
from csgpt.complete.verdict import judge
from csgpt.examples import EXAMPLES
from csgpt.script import read_completion, write_pair

EXAMPLES_DIR = Path(__file__).resolve().parents[2] / "examples"
BOX = """# reuse: S6
import openmc
S1 = openmc.XPlane(x0=0.0)
S2 = openmc.XPlane(x0=40.0)
S3 = openmc.YPlane(y0=0.0)
S4 = openmc.YPlane(y0=20.0)
S5 = openmc.ZPlane(z0=0.0)
S6 = openmc.ZPlane(z0=10.0)
C1 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)
"""
"""A plain box with its top face to build on: the shipped model needs many rounds on it (issue 16)."""


@pytest.fixture(scope="module")
def shipped():
    return load_model(None)


@pytest.mark.parametrize("limit", [0.3, 2.0])
def test_a_tiny_budget_returns_within_it_and_says_why_nothing_passed(shipped, limit):
    lines: list[Progress] = []
    start = time.perf_counter()
    result = complete(BOX, model=shipped, time_limit=limit, progress=lines.append)
    took = time.perf_counter() - start
    assert took < limit + 1.0, f"{took:.2f} s for a time limit of {limit} s"
    assert result.settings["time_limit"] == limit
    assert result.timed_out or limit >= 1.0  # 0.3 s is too short for the box; 2 s may be enough
    if result.best is None:
        assert result.timed_out
        assert f"the time limit ({limit:g} s) was reached before any candidate passed" in result.why_none()
    else:  # what it returns has passed every check, time limit or not
        assert result.best.passed and all(result.checks.values())
    sampling = [p for p in lines if p.seconds_left is not None]
    assert sampling and all(p.time_limit == limit and 0 <= p.seconds_left <= limit for p in sampling)
    assert any(p.candidates == 8 for p in sampling)


def test_a_candidate_that_passed_before_time_is_up_is_returned(shipped, monkeypatch):
    """Time runs out as soon as a candidate's cells use every reuse surface: that candidate is the answer."""
    import importlib

    completing = importlib.import_module("csgpt.complete.complete")  # the module, not the function
    stepwise = importlib.import_module("csgpt.complete.stepwise")

    example = EXAMPLES_DIR / "stud_plate_base.py"
    script = read_input(example)
    prompted, _ = prompted_input(script, reuse_surfaces(script, None), "stud_plate_base")
    reuse = tuple(prompted.reuse)
    up = [False]
    accept = stepwise.Grown.accept

    def accept_and_maybe_end_time(self, sample, cells):
        accept(self, sample, cells)
        up[0] = up[0] or {s for c in cells for s in c.surfaces} >= set(reuse)

    class Watched(Deadline):
        @property
        def expired(self) -> bool:
            return up[0] or super().expired

    monkeypatch.setattr(stepwise.Grown, "accept", accept_and_maybe_end_time)
    monkeypatch.setattr(completing, "Deadline", Watched)
    for seed in range(4):
        up[0] = False
        result = complete(example, model=shipped, seed=seed, time_limit=120)
        if up[0]:
            break
    assert up[0], "no candidate used every reuse surface"
    assert result.timed_out
    assert result.best is not None, result.why_none()
    assert result.best.passed and all(result.checks.values())
    assert any("time limit" in p for c in result.candidates if not c.passed for p in c.problems)


def test_a_candidate_stopped_with_every_reuse_surface_used_ends_after_its_last_sound_cell():
    cells = EXAMPLES["boss_plate"]().cells
    input_text, output_text = write_pair(cells[:1], cells[1:2])
    context = read_input(input_text)
    reuse = tuple(context.reuse)
    done = read_completion(output_text, context)
    sample = Sample((1,), (output_text,), (-1.0,), 0.0, False)
    rejected = Sample((1, 2), (output_text, "S9 = openmc.XPlane(x0=1.0)\n"), (-1.0, -2.0), 0.0, False)
    row = Grown(sample, done.cells, end_allowed=True)
    row.stop("the time limit of 5 s was reached", rejected)
    assert row.cut_short and row.whole and not row.growing
    assert row.sample is sample and "last sound cell" in (row.gave_up or "")
    assert judge(row.sample.text, context, reuse).passed
    # Without every reuse surface used it may not end there: it stops as it stood.
    unused = Grown(sample, done.cells, end_allowed=False)
    unused.stop("the time limit of 5 s was reached", rejected)
    assert not unused.cut_short and unused.sample is rejected


def test_a_candidate_stuck_again_goes_back_further():
    states = [Sample(tuple(range(n)), ("x",) * n, (0.0,) * n, 0.0, False) for n in range(4)]
    row = Grown(states[0])
    for n in (1, 2, 3):
        row.accept(states[n], (None,) * n)  # type: ignore[arg-type]
    for _ in range(4):
        row.reject(states[3], "stuck", redraws=100, done=False)
    assert len(row.sample.ids) == 2  # stuck once: back one cell
    for _ in range(4):
        row.reject(states[3], "stuck", redraws=100, done=False)
    assert len(row.sample.ids) == 0  # stuck again before getting further: back two more


def test_the_time_spent_fitting_the_prompt_counts_against_the_limit(shipped, monkeypatch):
    """A real part's prompt can take seconds to cut to fit (its cells' contacts): the search gets what is left."""
    import importlib

    completing = importlib.import_module("csgpt.complete.complete")
    fitted = completing._fitted

    def slow(prompt, loaded, say):
        time.sleep(1.5)
        return fitted(prompt, loaded, say)

    monkeypatch.setattr(completing, "_fitted", slow)
    start = time.perf_counter()
    result = complete(BOX, model=shipped, fit=True, time_limit=2.0)
    took = time.perf_counter() - start
    assert took < 2.0 + 1.0, f"{took:.2f} s for a time limit of 2 s, 1.5 s of it fitting"
    assert result.timings["preparing"] >= 1.5 and result.seconds <= 2.0 + 1.0
    assert result.timings["sampling"] <= 2.0 - 1.5 + 0.6


def test_a_prompt_cut_to_fit_finds_the_cells_nearest_the_faces_once(shipped, monkeypatch):
    """Each try of the cut takes a prefix of one order (its contacts checked once), and each
    prefix is the cells that cells_around keeps."""
    import importlib

    from csgpt.complete.inputs import cells_around, kept_cells, nearest_first
    from csgpt.script import read_script, write_script
    from tests.complete.test_complete import _row_of_blocks

    completing = importlib.import_module("csgpt.complete.complete")
    found = []
    monkeypatch.setattr(completing, "nearest_first", lambda *a: found.append(nearest_first(*a)) or found[-1])
    cells = _row_of_blocks()
    script = write_script(cells, reuse=(cells[-1].halfspaces[1].surface,))
    result = complete(script, model=shipped, fit=True, time_limit=1)
    assert len(found) == 1 and 1 < len(result.input.cells) < len(cells)
    whole = read_script(script)
    for n in (1, 2, 5):
        assert cells_around(whole, whole.reuse, n).cells == kept_cells(whole, found[0][:n]).cells
        assert len(kept_cells(whole, found[0][:n]).cells) == n
