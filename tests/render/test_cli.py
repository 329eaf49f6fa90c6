"""``csgpt render``: full scripts, pairs, --split, and bad input as one line with exit 2."""

from pathlib import Path

import pytest

from csgpt import cli
from csgpt.cli import render as render_command
from tests.render.test_views import decode_png, hues

ROOT = Path(__file__).parents[2]
GOLDEN = ROOT / "tests" / "script" / "golden"


def run(monkeypatch, *argv):
    if render_command not in cli.COMMANDS:
        monkeypatch.setattr(cli, "COMMANDS", (*cli.COMMANDS, render_command))
    return cli.main(["render", *map(str, argv)])


def test_render_a_pair(monkeypatch, tmp_path, capsys):
    out = tmp_path / "manifold.png"
    code = run(monkeypatch, GOLDEN / "manifold_input.py", GOLDEN / "manifold_output.py", "-o", out, "--size", 96)
    assert code == 0 and "1 input and 2 output cells" in capsys.readouterr().out
    grey, green, _ = hues(decode_png(out.read_bytes()))
    assert grey.mean() > 0.05 and green.mean() > 0.01


def test_render_a_full_script_with_a_split(monkeypatch, tmp_path):
    out = tmp_path / "pillar.png"
    assert run(monkeypatch, ROOT / "examples" / "pillar_block.py", "--split", 4, "-o", out, "--size", 64) == 0
    grey, green, _ = hues(decode_png(out.read_bytes()))
    assert grey.mean() > 0.01 and green.mean() > 0.05


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["examples/hostile/import_os.py"], "import_os.py:"),
        (["missing.py"], "cannot read the script"),
        (["examples/boss_plate.py", "--split", "2"], "K must be within 0..1"),
        (["tests/script/golden/manifold_input.py", "examples/boss_plate.py"], "must not import"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(monkeypatch, tmp_path, capsys, argv, message):
    monkeypatch.chdir(ROOT)
    assert run(monkeypatch, *argv, "-o", tmp_path / "x.png") == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("csgpt render:") and message in err and "\n" not in err
    assert not (tmp_path / "x.png").exists()


def test_render_a_part_with_tilted_planes(monkeypatch, tmp_path, capsys):
    out = tmp_path / "chamfered.png"
    assert run(monkeypatch, ROOT / "examples" / "chamfered_block.py", "--split", 1, "-o", out, "--size", 64) == 0
    assert "1 input and 1 output cells" in capsys.readouterr().out
    grey, green, _ = hues(decode_png(out.read_bytes()))
    assert grey.mean() > 0.05 and green.mean() > 0.01
