"""The edit format: how "change this part so" is put to a model and how its answer reads.

An edit's prompt is the whole part's script under one header line, ``# edit: <instruction>``. Its
answer names the part's cells to remove on one line, then writes the cells to add as a completion
of the part would (new surfaces and cells numbered on from the part's, the part's surfaces by
their names)::

    # remove: C2 C5
    S14 = openmc.ZCylinder(x0=20.0, y0=10.0, r=4.0)
    C7 = openmc.Cell(region=+S3 & -S4 & -S14)

``# remove: none`` removes nothing; an answer of the remove line alone adds nothing. The part after
the edit is the part's cells but the removed ones, then the added ones. Naming what to remove,
rather than writing the whole part again, keeps every other cell exactly as it was by construction
and makes the answer as short as the change.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from csgpt.csg.cells import Cell
from csgpt.errors import ScriptError, abridged
from csgpt.script.lines import CELL_NAME
from csgpt.script.model import Script
from csgpt.script.reader import read_completion
from csgpt.script.writer import write_pair

__all__ = [
    "EDIT_PREFIX",
    "NOTHING",
    "REMOVE_PREFIX",
    "EditAnswer",
    "edit_answer",
    "edit_prompt",
    "kept_context",
    "read_edit_answer",
    "read_remove_line",
    "remove_line",
]

EDIT_PREFIX = "# edit:"
REMOVE_PREFIX = "# remove:"
NOTHING = "none"


def edit_prompt(part_script: str, instruction: str) -> str:
    """The prompt of an edit: the part's script (without its header) under ``# edit: <instruction>``.

    Raises:
        ScriptError: the instruction is blank or more than one line.
    """
    instruction = instruction.strip()
    if not instruction or "\n" in instruction or "\r" in instruction:
        raise ScriptError(f"an edit's instruction must be one line of words, got {abridged(repr(instruction))}", 1, 1)
    body = [line for line in part_script.splitlines() if not line.startswith("#")]
    return "\n".join([f"{EDIT_PREFIX} {instruction}", *body]) + "\n"


def remove_line(removed: Sequence[int]) -> str:
    """The remove line naming cells by their 0-based index: ``# remove: C2 C5``, or ``# remove: none``."""
    names = " ".join(f"C{i + 1}" for i in sorted(removed))
    return f"{REMOVE_PREFIX} {names or NOTHING}"


def read_remove_line(line: str, cells: int) -> tuple[int, ...]:
    """The 0-based indices a remove line names, in ascending order (untrusted text: parsed, checked).

    Args:
        line: the line, with or without its newline.
        cells: how many cells the part has.

    Raises:
        ScriptError: it is no remove line, names something other than a cell of the part, or a cell twice.
    """
    line = line.rstrip("\n")
    if not line.startswith(REMOVE_PREFIX):
        raise ScriptError(f"an edit starts with {REMOVE_PREFIX!r}, not {abridged(repr(line))}", 1, 1)
    words = line[len(REMOVE_PREFIX) :].split()
    if words == [NOTHING]:
        return ()
    if not words:
        raise ScriptError(f"the remove line names no cell; write {REMOVE_PREFIX} {NOTHING} to remove none", 1, 1)
    found = []
    for word in words:
        if not CELL_NAME.fullmatch(word) or int(word[1:]) > cells:
            raise ScriptError(f"the remove line names {abridged(repr(word))}, not a cell C1..C{cells}", 1, 1)
        found.append(int(word[1:]) - 1)
    if len(set(found)) != len(found):
        raise ScriptError("the remove line names a cell twice", 1, 1)
    return tuple(sorted(found))


def edit_answer(part: Sequence[Cell], removed: Sequence[int], added: Sequence[Cell]) -> str:
    """The answer of an edit of ``part`` that removes the cells at ``removed`` and adds ``added``, in this order."""
    lines = remove_line(removed) + "\n"
    if added:
        lines += write_pair(part, added)[1]
    return lines


@dataclass(frozen=True)
class EditAnswer:
    """An edit's answer, read against its part.

    Attributes:
        removed: the 0-based indices of the part's cells it removes, ascending.
        kept: the part's other cells, in order: the context the added cells continue.
        added: the cells it adds (``names``: every surface name in scope, the part's and the new).
    """

    removed: tuple[int, ...]
    kept: Script
    added: Script

    @property
    def cells(self) -> tuple[Cell, ...]:
        """The part after the edit: the kept cells, then the added ones."""
        return self.kept.cells + self.added.cells


def kept_context(part: Script, removed: Sequence[int]) -> Script:
    """The part's cells but ``removed``, under the part's surface names: what added cells continue."""
    gone = set(removed)
    return Script(tuple(c for i, c in enumerate(part.cells) if i not in gone), names=part.names)


def read_edit_answer(text: str, part: Script) -> EditAnswer:
    """Read an edit's answer (untrusted model output) against ``part`` (read from the prompt's script).

    Raises:
        ScriptError: the remove line or the added cells do not read (see :func:`read_remove_line`
            and :func:`~csgpt.script.reader.read_completion`).
    """
    first, _, rest = text.partition("\n")
    removed = read_remove_line(first, len(part.cells))
    kept = kept_context(part, removed)
    added = read_completion(rest, kept, begun=True) if rest.strip() else Script((), names=part.names)
    return EditAnswer(removed, kept, added)
