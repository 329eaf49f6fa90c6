import json
from dataclasses import replace
from pathlib import Path

import pytest

from csgpt.cli import main
from csgpt.complete import Completion, GrammarLimits, complete, load_model
from csgpt.errors import CsgptError, ScriptError
from csgpt.examples import EXAMPLES
from csgpt.script import read_completion, write_script
from csgpt.script.writer import write_pair

# Bounds under which every candidate must end well within the token limit.
SHORT = GrammarLimits(max_new_surfaces=2, max_cells=1, max_halfspaces=4, integer_digits=2)


@pytest.fixture(scope="module")
def source():
    cells = EXAMPLES["boss_plate"]().cells
    return write_pair(cells[:1], cells[1:])[0]


def test_every_candidate_under_the_grammar_parses(model, source):
    result = complete(source, model=model, num_candidates=6, max_new_tokens=400, limits=SHORT, seed=3, stepwise=False)
    assert isinstance(result, Completion) and len(result.candidates) == 6
    for c in result.candidates:
        assert c.verdict.checks["parses"], c.problems  # syntax cannot fail
        assert c.log_prob < 0 and c.tokens > 0
        assert read_completion(c.text, result.input).cells == c.script.cells
    passed = [c for c in result.candidates if c.passed]
    assert result.best == (max(passed, key=lambda c: c.log_prob) if passed else None)
    assert result.rejected == 6 - len(passed)


def test_without_the_grammar_an_undertrained_model_writes_broken_scripts(model, source):
    result = complete(
        source, model=model, num_candidates=6, max_new_tokens=60, constrained=False, seed=3, stepwise=False
    )
    assert not all(c.verdict.checks["parses"] for c in result.candidates)
    assert result.best is None and "none of the 6 candidates" in result.why_none()


def test_cells_checked_as_written_give_candidates_that_pass_when_they_end(model, source):
    result = complete(source, model=model, num_candidates=4, max_new_tokens=160, limits=SHORT, seed=1, redraws=3)
    assert len(result.candidates) == 4 and result.settings["stepwise"]
    for c in result.candidates:
        assert 0 <= c.redraws <= 4
        if c.script is not None:  # what a candidate wrote is a whole completion of the input
            assert read_completion(c.text, result.input).cells == c.script.cells
    assert result.redraws == sum(c.redraws for c in result.candidates)


def test_the_seed_makes_it_reproducible(model, source):
    def texts(seed):
        return [c.text for c in complete(source, model=model, num_candidates=3, limits=SHORT, seed=seed).candidates]

    assert texts(5) == texts(5)
    assert texts(5) != texts(6)


def test_greedy_decoding_samples_one_candidate(model, source):
    result = complete(source, model=model, temperature=0, limits=SHORT)
    assert len(result.candidates) == 1


def test_reuse_names_the_prompt_and_the_checks(model, source):
    result = complete(source, ["S1", "S5"], model=model, num_candidates=2, limits=SHORT)
    assert result.reuse_names == ("S1", "S5")
    assert result.input_script.startswith("# reuse: S1 S5\n")


@pytest.mark.parametrize(
    "reuse, message",
    [(["S99"], "S99 are not defined by the input"), ([], "at least one reuse surface")],
)
def test_bad_reuse_is_refused(model, source, reuse, message):
    with pytest.raises(CsgptError, match=message):
        complete(source, reuse, model=model)


def test_bad_inputs_are_refused(model, source, tmp_path):
    no_reuse = write_script(EXAMPLES["boss_plate"]().cells[:1])
    with pytest.raises(CsgptError, match="no reuse line"):
        complete(no_reuse, model=model)
    with pytest.raises(ScriptError, match="not defined"):
        complete("import openmc\nC1 = openmc.Cell(region=+S1)\n", model=model)
    with pytest.raises(CsgptError, match="no such file"):
        complete(tmp_path / "missing.py", model=model)
    with pytest.raises(CsgptError, match="trained without texts"):
        complete(source, text="a boss on top", model=model)
    with pytest.raises(CsgptError, match="does not exist"):
        complete(source, model=tmp_path / "no-model")


def _row_of_blocks():
    """A row of 45 touching blocks of odd sizes: a valid part whose script (1,556 tokens) fills a 1,024-token
    context."""
    from csgpt.csg.shapes import box

    edges = [0.0]
    for i in range(45):
        edges.append(round(edges[-1] + 1.123457 + 0.01 * i, 6))
    return [box((edges[i], 0.0, 0.0), (edges[i + 1], 7.654321, 3.210987)) for i in range(45)]


def test_an_input_that_leaves_no_room_for_a_cell_is_refused_with_its_size():
    model = load_model(None)  # the shipped model, which reads 1,024 tokens
    cells = _row_of_blocks()
    script = write_script(cells, reuse=(cells[-1].halfspaces[1].surface,))
    with pytest.raises(CsgptError, match=r"the prompt is \d+ tokens .* fewer than a cell takes .* fewer cells"):
        complete(script, model=model, num_candidates=2)


def test_an_input_too_long_for_the_model_is_fitted_to_it():
    from csgpt.complete.inputs import cells_around, prompted_input
    from csgpt.complete.settings import FIT_ROOM
    from csgpt.script import read_script
    from csgpt.train.prompts import encode_prompt

    model = load_model(None)
    cells = _row_of_blocks()
    script = write_script(cells, reuse=(cells[-1].halfspaces[1].surface,))
    said = []
    result = complete(script, model=model, fit=True, time_limit=3, progress=lambda p: said.append(p.stage))
    kept = len(result.input.cells)
    assert 1 < kept < len(cells) and f"prompting {kept} of the input's 45 cells" in " ".join(said)
    assert result.whole_input is not None and result.part_input_cells == tuple(cells)

    def room(n):  # what the model has left after n cells around the reuse surface
        part = cells_around(read_script(script), result.reuse, n)
        return model.context_length - len(encode_prompt(model.tokenizer, prompted_input(part, part.reuse, "")[1]))

    assert room(kept) >= FIT_ROOM > room(kept + 1)  # as many cells as leave the room


def test_cli_fits_an_input_too_long_for_the_model_unless_told_how_many_cells(tmp_path, capsys):
    cells = _row_of_blocks()
    path = tmp_path / "row.py"
    path.write_text(write_script(cells, reuse=(cells[-1].halfspaces[1].surface,)))
    quick = ["-o", str(tmp_path / "out"), "--time-limit", "2", "--no-render", "--no-step"]
    status = main(["complete", str(path), *quick])  # built on the last block's end face: the box under it
    assert status in (0, 1) and "prompting the box of the input's cells under the faces" in capsys.readouterr().err
    status = main(["complete", str(path), *quick, "--beside"])
    assert status in (0, 1) and "of the input's 45 cells, those around the reuse surfaces" in capsys.readouterr().err
    status = main(["complete", str(path), "-o", str(tmp_path / "out"), "--cells", "45"])
    assert status == 2 and "fewer than a cell takes" in capsys.readouterr().err


def test_a_fitted_completion_is_written_after_the_whole_input():
    import dataclasses

    from csgpt.complete.complete import Candidate
    from csgpt.complete.verdict import judge
    from csgpt.script import read_script

    cells = _row_of_blocks()
    whole = read_script(write_script(cells))
    prompted = read_script(write_script(cells[-1:], reuse=(cells[-1].halfspaces[1].surface,)))
    on_end = "S7 = openmc.XPlane(x0=70.0)\nC2 = openmc.Cell(region=+S2 & -S7 & +S3 & -S4 & +S5 & -S6)\n"
    best = Candidate(on_end, -1.0, 10, judge(on_end, prompted, prompted.reuse))
    assert best.passed, best.problems
    result = Completion(
        prompted, write_script(prompted.cells, prompted.reuse), prompted.reuse, None, (best,), best, 1.0
    )
    assert read_script(result.full_script()).cells == (*cells[-1:], *best.script.cells)  # the prompted input only
    fitted = dataclasses.replace(result, whole_input=whole)
    part = read_script(fitted.full_script())
    assert part.cells == (*cells, *best.script.cells) and fitted.part_input_cells == tuple(cells)
    assert fitted.completion_script() == result.completion_script()  # named as in the prompt, as input.py is


def test_a_candidate_is_checked_against_the_cells_the_prompt_left_out():
    from csgpt.complete.stepwise import _step_problem
    from csgpt.complete.verdict import judge
    from csgpt.csg.shapes import box
    from csgpt.script import read_script

    prompted, beside = box((0, 0, 0), (10, 10, 10)), box((0, 10, 0), (10, 20, 10))
    context = read_script(write_script([prompted], reuse=(prompted.halfspaces[5].surface,)))
    part = [beside, *context.cells]  # the whole input: the box beside first, so that it is C1
    on_top = (
        "S7 = openmc.ZPlane(z0=15.0)\nS8 = openmc.YPlane(y0={y})\n"
        "C2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S8 & +S6 & -S7)\n"
    )
    for y in (10.0, 12.0, 20.0):  # on top of the prompted box, and of part or all of the one beside: clear of both
        assert judge(on_top.format(y=y), context, context.reuse, part=part).passed
    inside = "S7 = openmc.YPlane(y0=15.0)\nC2 = openmc.Cell(region=+S1 & -S2 & +S4 & -S7 & +S5 & -S6)\n"
    assert judge(inside, context, context.reuse).passed  # beside the prompted box, within the one left out
    verdict = judge(inside, context, context.reuse, part=part)
    assert not verdict.passed and verdict.checks["overlap_free"] is False
    assert "C1 and C3 share" in verdict.problems[0]  # named as in the whole part
    assert _step_problem(inside, context)[0] is None
    problem, _ = _step_problem(inside, context, part=part)
    assert problem is not None and problem.reason == "the cell overlaps C1"
    far = (
        "S7 = openmc.XPlane(x0=30.0)\nS8 = openmc.XPlane(x0=40.0)\n"
        "C2 = openmc.Cell(region=+S7 & -S8 & +S3 & -S4 & +S5 & -S6)\n"
    )
    assert judge(far, context, (), part=part).problems == ("cells C3 do not touch the input",)


def test_a_model_of_another_prompt_format_is_refused(model_dir, tmp_path, source):
    import shutil

    other = tmp_path / "old-model"
    shutil.copytree(model_dir, other)
    card = json.loads((other / "csgpt.json").read_text())
    (other / "csgpt.json").write_text(json.dumps({**card, "prompt_format": 0}))
    with pytest.raises(CsgptError, match="prompt format 0"):
        load_model(other)


def test_cli_writes_nothing_when_no_candidate_passes(model_dir, source, tmp_path, capsys):
    script = tmp_path / "in.py"
    script.write_text(source)
    out = tmp_path / "out"
    status = main(["complete", str(script), "-o", str(out), "--model", str(model_dir), "--max-new-tokens", "8"])
    assert status == 1 and not out.exists()
    assert "did not end" in capsys.readouterr().err


def test_cli_bad_input_exits_2(model_dir, source, tmp_path, capsys):
    script = tmp_path / "in.py"
    script.write_text(source)
    status = main(["complete", str(script), "-o", str(tmp_path / "o"), "--model", str(model_dir), "--reuse", "S42"])
    assert status == 2 and "S42" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_the_best_candidate_has_most_of_the_text_then_the_highest_log_probability():
    from csgpt.complete import Candidate, best_of
    from csgpt.complete.verdict import CHECKS, Verdict

    passed, failed = Verdict(None, dict.fromkeys(CHECKS, True)), Verdict(None, {"parses": False}, ("it did not parse",))
    likely = Candidate("a", -1.0, 3, passed, follows=0.5)
    follows = Candidate("b", -9.0, 3, passed, follows=1.0)
    follows_likelier = Candidate("c", -5.0, 3, passed, follows=1.0)
    unread = Candidate("d", -0.5, 3, failed)
    assert best_of([likely, follows, follows_likelier, unread]) is follows_likelier
    assert best_of([likely, unread]) is likely
    without_text = [Candidate("a", -2.0, 3, passed), Candidate("b", -1.0, 3, passed)]
    assert best_of(without_text) is without_text[1]
    assert best_of([unread]) is None


def test_built_on_a_face_the_best_candidate_stays_on_it_after_the_text_then_the_most_likely():
    from csgpt.complete import Candidate, best_of
    from csgpt.complete.verdict import CHECKS, Verdict

    passed = Verdict(None, dict.fromkeys(CHECKS, True))
    past_the_edge = Candidate("a", -1.0, 3, passed, overhang=10.0)
    on_it = Candidate("b", -9.0, 3, passed, overhang=0.0)
    on_it_likelier = Candidate("c", -5.0, 3, passed, overhang=0.0)
    assert best_of([past_the_edge, on_it, on_it_likelier]) is on_it_likelier
    assert best_of([past_the_edge, Candidate("d", -2.0, 3, passed, overhang=None)]) is past_the_edge
    with_text = [replace(past_the_edge, follows=1.0), replace(on_it, follows=0.5)]
    assert best_of(with_text) is with_text[0]  # what the text asks for comes first


def test_the_completion_written_leaves_out_the_surfaces_the_model_never_used():
    """The model may define a surface it then does not use, or one the input already has."""
    from csgpt.complete import Candidate, Completion
    from csgpt.complete.verdict import CHECKS, Verdict
    from csgpt.examples import EXAMPLES
    from csgpt.script import read_completion, read_script, write_script

    context = read_script(write_script(EXAMPLES["boss_plate"]().cells[:1]))  # a 40 x 20 x 10 plate
    top = max(int(n[1:]) for n in context.names)
    text = (
        f"S{top + 1} = openmc.XPlane(x0=123.0)\n"  # never used
        f"S{top + 2} = openmc.ZPlane(z0=30.0)\n"
        f"S{top + 3} = openmc.XPlane(x0=0.0)\n"  # the input's S1 again
        f"C2 = openmc.Cell(region=+S{top + 3} & -S2 & +S3 & -S4 & +S6 & -S{top + 2})\n"
    )
    read = read_completion(text, context)
    best = Candidate(text, -1.0, 30, Verdict(read, dict.fromkeys(CHECKS, True)))
    result = Completion(context, write_script(context.cells), (), None, (best,), best, 1.0)
    written = result.completion_script()
    assert "123" not in written and f"S{top + 1} = openmc.ZPlane(z0=30" in written
    assert "XPlane" not in written and "region=+S1 & -S2" in written
    assert read_completion(written, context).cells == read.cells
    assert result.full_script().endswith(written)


def test_a_part_too_long_for_the_model_built_on_its_end_face_is_answered_beyond_that_face():
    """The shipped model, prompted with the box under the face in its own frame, builds on the face."""
    from csgpt.cad.checks import check_cells
    from csgpt.csg.aligned import bounding_box
    from csgpt.script import read_script

    model = load_model(None)
    cells = _row_of_blocks()
    end = cells[-1].halfspaces[1].surface  # the row's +x end face
    script = write_script(cells, reuse=(end,))
    for seed in range(3):
        result = complete(script, model=model, fit=True, on_faces=True, seed=seed)
        if result.best is not None:
            break
    assert result.best is not None, result.why_none()
    assert result.frame is not None and len(result.input.cells) == 1  # the box, turned: +x is its top
    lo, _ = bounding_box(result.cells)
    assert lo[0] >= end.offset - 1e-6  # beyond the end face, where the part is
    assert any(h.surface == end and h.sense > 0 for c in result.cells for h in c.halfspaces)  # on the face itself
    part = read_script(result.full_script())
    assert part.cells[:45] == tuple(cells) and len(part.cells) == 45 + len(result.cells)
    report = check_cells(part.cells)
    assert report.cells_valid and report.overlap_free and report.connected  # one sound part


@pytest.mark.parametrize("face", ["S5", "S1"])  # the box's bottom face, its -x side
def test_a_part_built_on_its_bottom_or_a_side_is_prompted_turned_and_answered_beyond_that_face(face):
    """Built on as it is, the model would have to write coordinates below zero, as no training part has."""
    from csgpt.cad.checks import check_cells
    from csgpt.csg.aligned import bounding_box
    from csgpt.script import read_script

    box_script = read_script((Path(__file__).parents[2] / "examples" / "simple" / "box.py").read_text())
    plane = box_script.names[face]
    said = []
    for seed in range(3):
        result = complete(box_script, [face], seed=seed, on_faces=True, progress=lambda p: said.append(p.stage))
        if result.best is not None:
            break
    assert result.best is not None, result.why_none()
    assert result.frame is not None and f"prompting the input turned so that {face} is its top" in said
    _, hi = bounding_box(result.cells)
    assert hi[plane.axis] <= plane.offset + 1e-6  # below the bottom face, before the -x side
    part = read_script(result.full_script())
    assert part.cells[0] == box_script.cells[0]  # the box as given, the completion mapped back to it
    report = check_cells(part.cells)
    assert report.cells_valid and report.overlap_free and report.connected
