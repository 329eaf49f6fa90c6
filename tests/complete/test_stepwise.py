"""Growing candidates cell by cell: the guard's masks on a part built by hand, and what growth returns."""

import pytest

from csgpt.complete.guard import CellTokens, ReferenceGuard
from csgpt.complete.stepwise import grow_candidates
from csgpt.complete.verdict import judge
from csgpt.errors import GeometryError
from csgpt.examples import EXAMPLES
from csgpt.script import read_completion, read_script
from tests.helpers import PLATE

NEW = "S7 = openmc.ZPlane(z0=8.0)\nS8 = openmc.ZPlane(z0=9.0)\nS9 = openmc.XPlane(x0=20.0)\n"  # S9 closes x > 10


@pytest.fixture(scope="module")
def guard(model):
    context = read_script(PLATE)
    tokens = CellTokens(model.tokenizer)
    return ReferenceGuard(tokens, context, [""], [context.cells]), tokens


def forbidden(guard, step):
    g, tokens = guard
    forbid = g(0, step)
    digits = {d for d, t in tokens.digits.items() if t in forbid}
    return digits, set(tokens.closers) <= set(forbid), set(tokens.enders) <= set(forbid)


def test_digits_that_lead_only_to_an_empty_cell_are_forbidden(guard):
    digits, _, _ = forbidden(guard, NEW + "C2 = openmc.Cell(region=+S2 & -S")
    assert digits >= {"1", "2"}  # x > 10 and x < 0, or x < 10: nothing
    assert "4" not in digits and "7" not in digits and "0" in digits  # y < 10 is not empty yet; no S0..
    digits, _, _ = forbidden(guard, NEW + "C2 = openmc.Cell(region=+S6 & -S")
    assert "5" in digits and "6" in digits and "7" not in digits and "8" not in digits  # z > 5 and z < 0: empty


def test_a_half_space_that_leaves_the_cell_no_way_to_touch_the_part_is_forbidden(guard):
    digits, _, _ = forbidden(guard, NEW + "C2 = openmc.Cell(region=+S2 & -S")
    assert "3" in digits  # x > 10 and y < 0 meets the plate along an edge only: no cell there touches it
    digits, _, _ = forbidden(guard, NEW + "C2 = openmc.Cell(region=+S2 & +S")
    assert "3" not in digits  # x > 10 and y > 0 still meets the plate's side x = 10 over an area


def test_a_half_space_whose_open_side_no_surface_of_the_step_could_close_is_forbidden(model):
    context = read_script(PLATE)
    tokens = CellTokens(model.tokenizer)
    guard = ReferenceGuard(tokens, context, [""], [context.cells]), tokens
    # Only a z plane is new: a cell at x > 10, against the plate's side, has no x plane to close it.
    digits, _, _ = forbidden(guard, "S7 = openmc.ZPlane(z0=8.0)\nC2 = openmc.Cell(region=+S3 & -S4 & +S")
    assert "2" in digits and "1" not in digits  # x > 10 is open for good; x > 0 is closed by S2


def test_a_surface_written_already_or_a_plane_that_cuts_nothing_is_forbidden(guard):
    digits, _, _ = forbidden(guard, NEW + "C2 = openmc.Cell(region=+S2 & -S4 & +S")
    assert "2" in digits  # written already
    assert "1" in digits  # x > 0 where x > 10 already: cuts nothing
    assert "4" in digits  # its other side: empty
    assert "3" not in digits and "5" not in digits


def test_an_unbounded_or_overlapping_cell_may_not_close_yet(guard):
    _, closers, enders = forbidden(guard, NEW + "C2 = openmc.Cell(region=+S6 & -S7 & +S1 & -S2 & +S3")
    assert closers and not enders  # unbounded in y: go on
    _, closers, enders = forbidden(guard, NEW + "C2 = openmc.Cell(region=+S5 & -S7 & +S1 & -S2 & +S3 & -S4")
    assert closers and not enders  # overlaps C1: more half-spaces may cut it away


def test_a_sound_cell_may_close_and_a_cell_apart_may_not_be_finished(guard):
    _, closers, enders = forbidden(guard, NEW + "C2 = openmc.Cell(region=+S6 & -S7 & +S1 & -S2 & +S3 & -S4")
    assert not closers and not enders
    _, closers, enders = forbidden(guard, NEW + "C2 = openmc.Cell(region=+S7 & -S8 & +S1 & -S2 & +S3 & -S4")
    assert enders  # bounded, clear and touching nothing: smaller cells never touch
    assert forbidden(guard, "S7 = openmc.ZPlane(z0=8.0)\n") == (set(), False, False)  # not in a cell line


@pytest.mark.parametrize("constrained", [True, False])
def test_grown_candidates_that_end_pass_every_check(model, constrained):
    from csgpt.complete import GrammarLimits
    from csgpt.train.prompts import encode_prompt

    context = read_script(PLATE)
    prompt = encode_prompt(model.tokenizer, PLATE, None)
    limits = GrammarLimits(max_new_surfaces=4, max_cells=2, max_halfspaces=8, integer_digits=2)
    grammar = model.grammar(len(context.names), len(context.cells), limits) if constrained else None
    grown = grow_candidates(
        model,
        prompt,
        context,
        context.reuse,
        num=3,
        temperature=1.0,
        max_new_tokens=120,
        seed=0,
        grammar=grammar,
        redraws=2,
    )
    assert len(grown) == 3
    for g in grown:
        assert not g.growing and g.redraws <= 3
        if g.sample.finished:
            assert judge(g.sample.text, context, context.reuse).passed
        else:
            assert g.gave_up


def test_a_row_stops_after_its_next_cell_line_or_dies_with_nothing_left_to_write(model):
    from csgpt.complete import GrammarLimits
    from csgpt.complete.sampling import sample_completions
    from csgpt.train.prompts import encode_prompt

    prompt = encode_prompt(model.tokenizer, PLATE, None)
    grammar = model.grammar(6, 1, GrammarLimits(max_new_surfaces=4, max_cells=2, max_halfspaces=8, integer_digits=2))
    common = dict(num=4, temperature=1.0, max_new_tokens=200, seed=0, grammar=grammar, stop_after_cell=True)
    for s in sample_completions(model, prompt, **common):
        lines = s.text.splitlines()
        assert s.finished or not s.text or [line[0] for line in lines].count("C") <= 1
        assert not s.dead
    everything = list(range(model.model.config.vocab_size))
    dead = sample_completions(model, prompt, **common, guard=lambda row, step: everything)
    for s in dead:
        assert s.dead and not s.finished and not s.text.endswith(")\n")


def test_a_stuck_candidate_ends_where_it_may_else_goes_back_a_cell():
    from csgpt.complete.sampling import Sample
    from csgpt.complete.stepwise import STUCK, Grown

    cells = read_script(PLATE).cells
    empty, first, bad = (
        Sample((), (), (), 0.0, False),
        Sample((1,), ("a",), (-1.0,), 0.0, False),
        Sample((1, 2), ("a", "b"), (-1.0, -1.0), 0.0, False),
    )
    row = Grown(empty)
    row.accept(first, cells)
    for _ in range(STUCK):
        row.reject(bad, "the cell is empty", redraws=99, done=False)
    assert row.sample == empty and not row.end_now  # it could not end: back to before its cell
    assert row.cells == () and row.misses == 0 and row.redraws == STUCK
    row.accept(first, cells)
    row.end_allowed = True
    for _ in range(STUCK):
        row.reject(bad, "the cell is empty", redraws=99, done=False)
    assert row.end_now and row.sample == first and row.growing
    row.reject(bad, "the cell is empty", redraws=2 * STUCK, done=False)
    assert row.gave_up and "the cell is empty" in row.gave_up and row.sample == bad and not row.growing


def test_a_sign_that_no_half_space_may_follow_is_forbidden(guard):
    g, tokens = guard
    # A sound box on top of C1: every other plane is written, empties it or cuts nothing.
    forbid = set(g(0, NEW + "C2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S6 & -S7"))
    assert set(tokens.signs["+"]) <= forbid and set(tokens.signs["-"]) <= forbid
    assert not set(tokens.closers) & forbid
    forbid = set(g(0, NEW + "C2 = openmc.Cell(region=+S1 & -S2 & +S6 & -S7"))  # y is still open
    assert not set(tokens.signs["+"]) & forbid and not set(tokens.signs["-"]) & forbid


def _kernel_fails(*_args, **_kwargs):
    raise GeometryError("BRepAlgoAPI_Fuse failed")


def test_a_cell_the_kernel_cannot_judge_is_a_rejected_step_not_an_error(monkeypatch):
    from csgpt.complete import stepwise

    monkeypatch.setattr(stepwise, "cell_fault", _kernel_fails)
    step = NEW + "C2 = openmc.Cell(region=+S6 & -S7 & +S1 & -S2 & +S3 & -S4)\n"
    problem, script = stepwise._step_problem(step, read_script(PLATE))
    assert problem is not None and problem.unjudged and "BRepAlgoAPI_Fuse" in problem.reason
    assert script is not None and len(script.cells) == 1


def test_the_guard_forbids_nothing_where_the_kernel_cannot_judge(guard, monkeypatch):
    from csgpt.complete import guard as guard_module

    monkeypatch.setattr(guard_module, "cell_fault", _kernel_fails)
    _, closers, enders = forbidden(guard, NEW + "C2 = openmc.Cell(region=+S6 & -S7 & +S1 & -S2 & +S3 & -S4")
    assert not closers and not enders


def test_kernel_failures_reject_cells_and_are_counted_never_ending_the_run(model, monkeypatch):
    from csgpt.complete import GrammarLimits, complete, completion_report, stepwise
    from csgpt.complete import guard as guard_module
    from csgpt.complete.verdict import cell_fault

    calls = {"step": 0}

    def every_other_fails(cell, before):
        calls["step"] += 1
        if calls["step"] % 2:
            raise GeometryError("BRepAlgoAPI_Fuse failed")
        return cell_fault(cell, before)

    monkeypatch.setattr(guard_module, "cell_fault", _kernel_fails)
    monkeypatch.setattr(stepwise, "cell_fault", every_other_fails)
    limits = GrammarLimits(max_new_surfaces=4, max_cells=2, max_halfspaces=8, integer_digits=2)
    result = complete(PLATE, model=model, num_candidates=3, max_new_tokens=160, limits=limits, seed=0, redraws=4)
    assert len(result.candidates) == 3 and calls["step"] > 0
    assert result.unjudged == sum(c.unjudged for c in result.candidates) > 0
    assert all(c.unjudged <= c.redraws for c in result.candidates)
    report = completion_report(result)
    assert report["unjudged"] == result.unjudged
    assert [c["unjudged"] for c in report["candidates"]] == [c.unjudged for c in result.candidates]


def test_a_step_that_defines_a_surface_again_under_a_new_name_is_rejected():
    from csgpt.complete import stepwise

    context = read_script(PLATE)
    twin = (
        "S7 = openmc.ZPlane(z0=5.0)\nS8 = openmc.ZPlane(z0=9.0)\n"
        "C2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S7 & -S8)\n"
    )
    problem, _ = stepwise._step_problem(twin, context)
    assert problem is not None and problem.reason == "it defines S7 as S6 again"
    fine = twin.replace("S7 = openmc.ZPlane(z0=5.0)\n", "").replace("+S7", "+S6").replace("S8", "S7")
    assert stepwise._step_problem(fine, context)[0] is None


def test_twins_within_the_input_are_the_users_and_do_not_reject_a_step():
    from csgpt.complete import stepwise

    context = read_script(PLATE.replace("C1 =", "S7 = openmc.ZPlane(z0=5.0)\nC1 ="))
    step = "S8 = openmc.ZPlane(z0=9.0)\nC2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S6 & -S8)\n"
    assert stepwise._step_problem(step, context)[0] is None


def test_once_a_candidate_ends_those_already_less_likely_stop_and_likelier_ones_grow_on():
    """With a text the search calls this only for an ended candidate that has all the text says."""
    from csgpt.complete.sampling import Sample
    from csgpt.complete.stepwise import Grown, _stop_outranked

    ended = Grown(Sample((1,), ("a",), (-2.0,), -0.5, True))  # log-probability -2.5 with its end marker
    likelier = Grown(Sample((1,), ("a",), (-1.0,), 0.0, False))
    less_likely = Grown(Sample((1, 2), ("a", "b"), (-2.0, -1.0), 0.0, False))
    _stop_outranked([ended, likelier, less_likely], ended.sample.log_prob)
    assert likelier.growing
    assert not less_likely.growing and "less likely than a candidate that had ended" in less_likely.gave_up


def test_a_half_space_that_leaves_the_cell_within_a_box_cell_before_it_is_forbidden(guard):
    # x in 0..10 and y in 0..10 already: z < 5 puts the cell inside the plate, whatever it becomes.
    digits, _, _ = forbidden(guard, NEW + "C2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S")
    assert "6" in digits and "7" not in digits  # z < 8 may still be cut clear of the plate by +S6


def _replay(guard, tokens, step: str) -> list[str]:
    """The references of ``step``'s cell line whose tokens the guard forbids, written as they are."""
    line = step.splitlines(keepends=True)[-1]
    head, line = step[: len(step) - len(line)], line.rstrip("\n")
    opening, region = line.split("region=")
    refs = region.removesuffix(")").split(" & ")
    text, refused = head + opening + "region=", []
    for k, ref in enumerate(refs):
        sign, number = ref[0], ref[2:]
        forbid = [set(guard(0, text + sign + "S" + number[:j])) for j in range(len(number) + 1)]
        follows = tokens.closers if k == len(refs) - 1 else tokens.signs[refs[k + 1][0]]
        if any(tokens.digits[d] in f for d, f in zip(number, forbid)) or all(t in forbid[-1] for t in follows):
            refused.append(ref)
        text += ref + " & "
    return refused


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_the_guard_forbids_no_token_of_a_sound_cell(model, name):
    """Every cell of the example parts (cylinders and tilted planes among them), written after the
    cells before it, in every pair of the part: the guard only ever forbids cells that cannot be sound."""
    from csgpt.complete.verdict import cell_fault
    from csgpt.script import write_pair

    cells = EXAMPLES[name]().cells
    tokens = CellTokens(model.tokenizer)
    replayed = 0
    for cut in range(1, len(cells)):
        source, output = write_pair(cells[:cut], cells[cut:])
        context = read_script(source)
        prefix = ""
        for step_cells, step in zip(read_completion(output, context).cells, _steps(output)):
            before = context.cells + (read_completion(prefix, context).cells if prefix else ())
            if cell_fault(step_cells, before) is not None:
                break  # the pair goes on from a cell the checks refuse here: the guard need not allow it
            guard = ReferenceGuard(tokens, context, [prefix], [before])
            assert _replay(guard, tokens, step) == [], (name, cut, step)
            replayed += 1
            prefix += step
    assert replayed >= len(cells) - 1


def _steps(output: str) -> list[str]:
    """A completion's steps: the surfaces each cell defines first, then its cell line."""
    steps, step = [], ""
    for line in output.splitlines(keepends=True):
        step += line
        if line.startswith("C"):
            steps.append(step)
            step = ""
    return steps


def test_the_input_side_of_a_face_built_on_is_forbidden_and_a_step_that_takes_it_rejected(model):
    from csgpt.complete.stepwise import _step_problem
    from csgpt.script.reuse import input_sides

    context = read_script(PLATE)
    tokens = CellTokens(model.tokenizer)
    closed = input_sides(context.cells, context.reuse)  # -S6: below the plate's top face
    beside = NEW + "C2 = openmc.Cell(region=+S2 & -S9 & +S3 & -S4 & +S5 & -S"  # x 10..20 beside the plate
    free = ReferenceGuard(tokens, context, [""], [context.cells]), tokens
    on_faces = ReferenceGuard(tokens, context, [""], [context.cells], closed), tokens
    assert "6" not in forbidden(free, beside)[0]  # z < 5 beside the plate: a sound cell
    digits, _, _ = forbidden(on_faces, beside)
    assert "6" in digits and "7" not in digits  # z < 8 may still follow
    step = NEW + "C2 = openmc.Cell(region=+S2 & -S9 & +S3 & -S4 & +S5 & -S6)\n"
    assert _step_problem(step, context)[0] is None
    problem, _ = _step_problem(step, context, closed)
    assert problem is not None and "built beside the faces: C2 takes -S6" in problem.reason


def test_a_step_under_the_face_built_on_is_rejected_though_it_takes_no_input_side():
    """Beside the plate from z = 0 to z = 9, bounded by S5 and S8, not S6: under the top face all the same."""
    from csgpt.complete.stepwise import _step_problem
    from csgpt.script.reuse import input_sides

    context = read_script(PLATE)
    closed = input_sides(context.cells, context.reuse)
    step = NEW + "C2 = openmc.Cell(region=+S2 & -S9 & +S3 & -S4 & +S5 & -S8)\n"
    assert _step_problem(step, context)[0] is None
    problem, _ = _step_problem(step, context, closed)
    assert problem is not None
    assert problem.reason == "it is built under the faces: C2 has 500 mm^3 on the input's side (-S6)"
    above = NEW + "C2 = openmc.Cell(region=+S1 & -S9 & +S3 & -S4 & +S6 & -S8)\n"  # overhangs, all above z = 5
    assert _step_problem(above, context, closed)[0] is None


def test_a_stud_beside_the_others_may_take_their_top_as_a_bound_but_not_with_the_plates_inside(model):
    """The stud plate built on at S4 (the plate's top) and S7 (the studs' top): a new stud takes +S4 and -S7."""
    from pathlib import Path

    from csgpt.complete.stepwise import _step_problem
    from csgpt.script.reuse import input_sides

    example = Path(__file__).resolve().parents[2] / "examples" / "stud_plate_base.py"
    context = read_script(example.read_text())
    tokens = CellTokens(model.tokenizer)
    closed = input_sides(context.cells, context.reuse)  # -S4 and -S7
    guard = ReferenceGuard(tokens, context, [""], [context.cells], closed), tokens
    pin = "S10 = openmc.ZCylinder(x0=5.0, y0=5.0, r=3.0)\n"
    assert "7" not in forbidden(guard, pin + "C4 = openmc.Cell(region=+S4 & -S")[0]
    assert "7" in forbidden(guard, pin + "C4 = openmc.Cell(region=-S4 & -S")[0]  # under the plate's top and the studs'
    stud = pin + "C4 = openmc.Cell(region=+S4 & -S7 & -S10)\n"
    assert _step_problem(stud, context, closed)[0] is None
    ring = pin + "S11 = openmc.ZPlane(z0=6.0)\nC4 = openmc.Cell(region=+S11 & -S7 & -S10)\n"  # stands on no face
    problem, _ = _step_problem(ring, context, closed)
    assert problem is not None and "built beside the faces: C4 takes -S7" in problem.reason


def test_waiting_for_a_candidate_the_choice_prefers_ends_after_twice_the_first_ones_time(model, monkeypatch):
    """With no ended candidate unbeaten (none stays on the face, say), the search waits for one until
    it has run PATIENCE times as long as the first took to end, then settles for what has ended:
    the less likely stop and the rejected draw no more. A text's condition (``enough``) is kept to."""
    import math

    from csgpt.complete import GrammarLimits, stepwise
    from csgpt.train.prompts import encode_prompt

    context = read_script(PLATE)
    limits = GrammarLimits(max_new_surfaces=4, max_cells=2, max_halfspaces=8, integer_digits=2)
    common = dict(
        num=6,
        temperature=1.0,
        max_new_tokens=120,
        seed=0,
        grammar=model.grammar(len(context.names), len(context.cells), limits),
        redraws=6,
        unbeaten=lambda cells: False,
    )
    prompt = encode_prompt(model.tokenizer, PLATE, None)

    def settled(rows) -> bool:
        return any(g.gave_up and ("had ended" in g.gave_up) for g in rows)

    monkeypatch.setattr(stepwise, "PATIENCE", math.inf)
    waiting = grow_candidates(model, prompt, context, context.reuse, **common)
    assert any(g.sample.finished for g in waiting) and not settled(waiting)
    monkeypatch.setattr(stepwise, "PATIENCE", 0.0)
    assert settled(grow_candidates(model, prompt, context, context.reuse, **common))
    kept_to = grow_candidates(model, prompt, context, context.reuse, **common, enough=lambda cells: False)
    assert not settled(kept_to)
