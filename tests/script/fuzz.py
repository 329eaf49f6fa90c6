"""Fuzzing the script reader and the checks behind it with hypothesis.

Scripts are the example parts' scripts and hostile ones, cut, spliced, with characters and
tokens replaced, inserted and deleted, and numbers pushed to extremes. Whatever comes in, the
reader returns a script or raises :class:`csgpt.errors.ScriptError` (with a line and a column),
and the checks of a script it returns answer or raise a :class:`csgpt.errors.CsgptError` (never
another exception), within their budget of work. ``make test`` runs a few hundred cases
(``tests/script/test_fuzz.py``); ``python bench/fuzz_reader.py`` runs as many as asked.
"""

from __future__ import annotations

import re
from pathlib import Path

from hypothesis import strategies as st

from csgpt.csg import check_part
from csgpt.errors import CsgptError, ScriptError
from csgpt.examples import EXAMPLES
from csgpt.script import read_script, write_script

__all__ = ["fuzzed_scripts", "read_and_check"]

ROOT = Path(__file__).resolve().parents[2]
SEEDS = [write_script(make().cells) for make in EXAMPLES.values()]
SEEDS += [p.read_text(encoding="utf-8") for p in sorted((ROOT / "examples" / "hostile").glob("*.py"))]
TOKENS = [
    "openmc.", "Plane(", "XPlane(x0=", "ZCylinder(", "Cell(region=", "+S", "-S", " & ", " | ", "~", "(", ")",
    "=", ",", "\n", "# reuse: ", "# text: ", "import os", "__import__", "1e308", "-0.0", "nan", "inf",
    "9" * 400, "0x1F", "1_000", "lambda: 0", "'", '"', "\\", "\ufeff", "Ｓ１", "\x00", "a=0.0, b=0.0, c=0.0",
]  # fmt: skip


NUMBER = re.compile(r"-?\d+\.\d+")
EXTREMES = st.sampled_from((0.0, -0.0, 1e-9, 1e-6, 0.5, 999999.999999, -999999.999999, 1e6, -1e6, 1e7)) | st.floats(
    -1e6, 1e6, allow_nan=False
)


@st.composite
def fuzzed_scripts(draw: st.DrawFn) -> str:
    """A seed script with a few random edits: of its text, or of its numbers (which keep it a script)."""
    text = draw(st.sampled_from(SEEDS))
    for _ in range(draw(st.integers(1, 6))):
        at = draw(st.integers(0, len(text)))
        kind = draw(st.sampled_from(("number", "number", "number", "insert", "delete", "replace", "cut", "splice")))
        numbers = list(NUMBER.finditer(text))
        if kind == "number" and numbers:
            m = numbers[draw(st.integers(0, len(numbers) - 1))]
            text = text[: m.start()] + repr(float(draw(EXTREMES))) + text[m.end() :]
        elif kind == "insert":
            text = text[:at] + draw(st.sampled_from(TOKENS) | st.text(max_size=5)) + text[at:]
        elif kind == "delete":
            text = text[:at] + text[at + draw(st.integers(1, 20)) :]
        elif kind == "replace":
            text = text[:at] + draw(st.sampled_from(TOKENS)) + text[at + draw(st.integers(1, 8)) :]
        elif kind == "cut":
            text = text[:at]
        else:
            other = draw(st.sampled_from(SEEDS))
            text = text[:at] + other[draw(st.integers(0, len(other))) :]
    return text


def read_and_check(text: str) -> str:
    """Read a script and check it; what happened, in a word. Anything but a CsgptError propagates."""
    try:
        script = read_script(text)
    except ScriptError as e:
        assert e.line >= 1 and e.column >= 1, e
        return "refused"
    try:
        check_part(script.part)
    except CsgptError:
        return "not checkable"
    return "checked"
