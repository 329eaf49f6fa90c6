import json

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


def test_an_input_that_leaves_no_room_for_a_cell_is_refused_with_its_size():
    from csgpt.csg.shapes import box

    model = load_model(None)  # the shipped model, which reads 1,024 tokens
    # A row of 45 touching blocks of odd sizes: a valid part whose script (1,556 tokens) fills its context.
    edges = [0.0]
    for i in range(45):
        edges.append(round(edges[-1] + 1.123457 + 0.01 * i, 6))
    cells = [box((edges[i], 0.0, 0.0), (edges[i + 1], 7.654321, 3.210987)) for i in range(45)]
    script = write_script(cells, reuse=(cells[-1].halfspaces[1].surface,))
    with pytest.raises(CsgptError, match=r"the prompt is \d+ tokens .* fewer than a cell takes .* fewer cells"):
        complete(script, model=model, num_candidates=2)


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
