"""The header of a script: its leading comment lines ``# reuse: S2 S6`` and ``# text: <one line>``.

The reuse line names the input's surfaces that a completion must use; the text line says in words
what the completion should be. The writer writes them in that order, before ``import openmc``;
the reader takes them from the comment lines the script starts with.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from csgpt.errors import ScriptError, abridged
from csgpt.script.lines import SURFACE_NAME

__all__ = ["HEADER", "REUSE_PREFIX", "TEXT_PREFIX", "header_lines", "read_header", "reuse_names"]

REUSE_PREFIX = "# reuse:"
TEXT_PREFIX = "# text:"
HEADER = re.compile(r"#\s*(reuse|text):(.*)")
"""A header line as the reader takes it: its kind and what follows the colon."""


def header_lines(reuse: Sequence[str], text: str | None) -> list[str]:
    """The header as the writer writes it: the reuse line naming ``reuse`` (if any), then the text line.

    Raises:
        ValueError: the text has a line break.
    """
    lines = []
    if reuse:
        lines.append(f"{REUSE_PREFIX} " + " ".join(reuse))
    if text is not None:
        if "\n" in text or "\r" in text:
            raise ValueError(f"a script's text must be one line, got {text!r}")
        lines.append(f"{TEXT_PREFIX} {text}")
    return lines


def read_header(text: str, source: str = "<script>") -> tuple[list[tuple[str, int, int]], str | None]:
    """The reuse names (each with its line and column) and the text of a script's leading comment lines.

    Raises:
        ScriptError: the reuse line names something that is not a surface ``S<n>``.
    """
    reuse: list[tuple[str, int, int]] = []
    note = None
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.startswith("#"):
            break
        m = HEADER.fullmatch(line.rstrip())
        if m and m.group(1) == "reuse":
            start = line.index(":") + 1
            for word in m.group(2).split():
                column = line.index(word, start) + 1
                start = column + len(word) - 1
                if not SURFACE_NAME.fullmatch(word):
                    raise ScriptError(
                        f"reuse line names {abridged(repr(word))}, not a surface S<n>", number, column, source
                    )
                reuse.append((word, number, column))
        elif m:
            note = m.group(2).strip()
    return reuse, note


def reuse_names(text: str) -> list[str]:
    """The surface names on a script's reuse line, in its order (none without one).

    Raises:
        ScriptError: the reuse line names something that is not a surface ``S<n>``.
    """
    return [name for name, _, _ in read_header(text)[0]]
