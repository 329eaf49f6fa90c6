"""A part in the script format's canonical form: written by the writer and read back by the reader.

The writer names the surfaces ``S1``, ``S2``, ... in the order the cells first use them and
rounds every number to the format's decimals; reading its text back gives the part exactly as a
model sees it in a prompt, under the names a person sees on the page.
"""

from __future__ import annotations

from collections.abc import Sequence

from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import Surface
from csgpt.script.model import Script
from csgpt.script.reader import read_script
from csgpt.script.writer import write_script

__all__ = ["canonical_script"]


def canonical_script(
    cells: Sequence[Cell], reuse: Sequence[Surface] = (), source: str = "<script>"
) -> tuple[Script, str]:
    """The part written in canonical form (with its reuse line) and read back, and that text.

    Args:
        cells: the part's cells.
        reuse: the surfaces of its reuse line.
        source: how errors name the text read back.

    Raises:
        ScriptError: the written text does not read back (a number that the format's decimals
            change too much); the error names ``source``, line and column.
        ValueError: a reuse surface is used by no cell.
    """
    text = write_script(cells, reuse)
    return read_script(text, source), text
