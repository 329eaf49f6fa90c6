import json

import pytest

import csgpt.cli
import csgpt.cli.train
from csgpt.cli import main

pytest.importorskip("torch")
pytest.importorskip("transformers")


@pytest.fixture(autouse=True)
def wired(monkeypatch):
    if csgpt.cli.train not in csgpt.cli.COMMANDS:
        monkeypatch.setattr(csgpt.cli, "COMMANDS", (*csgpt.cli.COMMANDS, csgpt.cli.train))


def test_train_command(data_dir, tmp_path, capsys):
    out = tmp_path / "model"
    argv = ["train", str(data_dir), "-o", str(out), "--hidden-size", "32", "--intermediate-size", "64"]
    argv += ["--num-layers", "1", "--num-heads", "2", "--num-kv-heads", "2", "--batch-size", "4", "--no-text"]
    assert main([*argv, "--max-steps", "3", "--no-progress"]) == 0
    assert "trained 3 steps" in capsys.readouterr().out
    card = json.loads((out / "csgpt.json").read_text())
    assert card["config"]["with_text"] is False and card["config"]["num_layers"] == 1
    assert main([*argv, "--max-steps", "4", "--resume"]) == 0  # the progress bar may change on resume
    assert json.loads((out / "csgpt.json").read_text())["training"]["resumed_from"] == [3]


def test_bad_settings_exit_2_with_every_problem(data_dir, tmp_path, capsys):
    assert main(["train", str(data_dir), "-o", str(tmp_path / "m"), "--batch-size", "0", "--lr", "0"]) == 2
    err = capsys.readouterr().err
    assert "--batch-size must be at least 1" in err and "--lr must be positive" in err and "Traceback" not in err
