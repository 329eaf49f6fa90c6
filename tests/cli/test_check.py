import json
import subprocess
import sys
from pathlib import Path

import pytest

from csgpt.cli import main
from csgpt.script.reader import Limits

ROOT = Path(__file__).parents[2]
EXAMPLES = ROOT / "examples"
GOLDEN = ROOT / "tests" / "script" / "golden"


def test_check_prints_volumes_contacts_and_verdict(capsys):
    assert main(["check", str(EXAMPLES / "boss_plate.py")]) == 0
    out = capsys.readouterr().out
    assert "C1" in out and "8000.000" in out and "1696.460" in out
    assert "contacts: C1-C2 113.097 mm^2" in out and "verdict: valid" in out


def test_check_json(capsys):
    assert main(["check", str(EXAMPLES / "pillar_block.py"), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert len(report["cells"]) == 10 and report["connected"] and report["overlaps"] == []
    assert {"cells": ["C1", "C2"], "area": 300.0} in report["contacts"]


def test_check_with_a_completion(capsys):
    code = main(["check", str(GOLDEN / "manifold_input.py"), str(GOLDEN / "manifold_output.py"), "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["reuse_missing"] == [] and report["valid"]
    assert [c["part"] for c in report["cells"]] == ["input", "completion", "completion"]


def test_an_invalid_part_exits_1(tmp_path, capsys):
    script = tmp_path / "overlap.py"
    script.write_text(
        "import openmc\n"
        + "".join(f"S{i + 1} = openmc.{'XYZ'[i // 2]}Plane({'xyz'[i // 2]}0={(i % 2) * 10.0})\n" for i in range(6))
        + "S7 = openmc.ZCylinder(x0=10.0, y0=5.0, r=3.0)\nS8 = openmc.ZPlane(z0=20.0)\n"
        + "C1 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)\nC2 = openmc.Cell(region=-S7 & +S5 & -S8)\n"
    )
    assert main(["check", str(script)]) == 1
    assert "INVALID: cells overlap" in capsys.readouterr().out


@pytest.mark.parametrize("path", sorted((EXAMPLES / "hostile").glob("*.py")), ids=lambda p: p.name)
def test_hostile_scripts_fail_cleanly_and_run_nothing(path, tmp_path):
    sentinel = tmp_path / "pwned"
    hostile = tmp_path / path.name
    hostile.write_text(path.read_text().replace("/tmp/csgpt-pwned", str(sentinel)))
    before = sorted(tmp_path.iterdir())
    result = subprocess.run(
        [sys.executable, "-m", "csgpt", "check", str(hostile)], capture_output=True, text=True, cwd=tmp_path
    )
    assert result.returncode == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"csgpt check: {hostile}:"), result.stderr
    assert not sentinel.exists()
    assert sorted(tmp_path.iterdir()) == before  # nothing written


@pytest.mark.parametrize(
    ("completion", "message"),
    [
        (lambda tmp: tmp / "missing.py", "cannot read the completion: No such file"),
        (lambda tmp: tmp, "is a folder"),
        (lambda tmp: _write(tmp / "latin1.py", b"# Fl\xe4che\n"), "not UTF-8"),
        (lambda tmp: Path("/dev/zero"), f"more than {Limits().max_chars} characters"),
    ],
    ids=["missing", "folder", "latin1", "endless"],
)
def test_an_unreadable_completion_is_one_line_and_exit_2(tmp_path, completion, message):
    path = completion(tmp_path)
    result = subprocess.run(
        [sys.executable, "-m", "csgpt", "check", str(GOLDEN / "manifold_input.py"), str(path)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 2 and result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"csgpt check: {path}:") and message in lines[0], result.stderr


def _write(path, data):
    path.write_bytes(data)
    return path


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("huge_int.py", "import openmc\nS1 = openmc.XPlane(x0=" + "9" * 400 + ")\n", "out of range"),
        ("tiny_normal.py", "import openmc\nS1 = openmc.Plane(a=1e-300, b=1e-300, c=0.0, d=0.0)\n", "too small"),
    ],
)
def test_absurd_numbers_are_one_line_and_exit_2(tmp_path, name, text, message):
    path = tmp_path / name
    path.write_text(text + "C1 = openmc.Cell(region=+S1)\n")
    result = subprocess.run(
        [sys.executable, "-m", "csgpt", "check", str(path)], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 2 and result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"csgpt check: {path}:2:") and message in lines[0], result.stderr


def test_a_script_without_end_is_refused_unread():
    result = subprocess.run(
        [sys.executable, "-m", "csgpt", "check", "/dev/zero"], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 2 and result.stderr.startswith("csgpt check: /dev/zero:1:1: the script is over")
