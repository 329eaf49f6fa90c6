"""The edit format: how "change this part so" is put to a model and how its answer reads.

An edit's prompt is the whole part's script, then one line, ``# edit: <instruction>``. Its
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

An edit that only moves surfaces (a plate made thicker, holes made narrower: every cell keeps its
half-spaces, some surfaces take new numbers) is answered in a second form: the surfaces to change on
one line, then each of them written again, every number as the prompt has it and, where it moves,
by how much::

    # change: S7 S16
    S7 = openmc.ZPlane(z0=10.0 + 5.0)
    S16 = openmc.ZCylinder(x0=15.0, y0=30.0, r=2.5 - 1.0)

Both lines are OpenMC Python. A model copies the old number from the prompt and the step from the
instruction ("5 mm thicker"), where the new number itself would need sums it does badly. The cells
that use a changed surface count as removed and added again, so the checks and the scores read both
forms alike.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import Surface, parameters
from csgpt.errors import ScriptError, abridged
from csgpt.script.lines import CELL_NAME, SURFACE_NAME
from csgpt.script.model import Script
from csgpt.script.reader import read_completion
from csgpt.script.writer import DECIMALS, format_number, write_pair

__all__ = [
    "CHANGE_PREFIX",
    "EDIT_PREFIX",
    "EDIT_PROMPT_FORMAT",
    "NOTHING",
    "REMOVE_PREFIX",
    "EditAnswer",
    "change_answer",
    "change_value",
    "edit_answer",
    "edit_prompt",
    "kept_context",
    "read_change_line",
    "read_edit_answer",
    "read_remove_line",
    "remove_line",
    "surface_changes",
]

EDIT_PREFIX = "# edit:"
EDIT_PROMPT_FORMAT = 2
"""The layout of an edit's prompt (:func:`edit_prompt`): a model is only as good as on the layout it
learnt. A shipped edit model's card records the format it was evaluated with; change this number
whenever :func:`edit_prompt` writes otherwise. Format 1 put the instruction first; 2 puts it last."""
REMOVE_PREFIX = "# remove:"
CHANGE_PREFIX = "# change:"
NOTHING = "none"


def edit_prompt(part_script: str, instruction: str) -> str:
    """The prompt of an edit: the part's script (without its header), then ``# edit: <instruction>``.

    The instruction comes last, next to the answer it decides: a small model reads its last lines
    best (on the same rows and training, exact edits of the family triples went from 0.15 with the
    instruction first to 0.36).

    Raises:
        ScriptError: the instruction is blank or more than one line.
    """
    instruction = instruction.strip()
    if not instruction or "\n" in instruction or "\r" in instruction:
        raise ScriptError(f"an edit's instruction must be one line of words, got {abridged(repr(instruction))}", 1, 1)
    body = [line for line in part_script.splitlines() if not line.startswith("#")]
    return "\n".join([*body, f"{EDIT_PREFIX} {instruction}"]) + "\n"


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


def change_value(old: float, new: float) -> str:
    """A number of a changed surface as the answer writes it: ``10.0`` where it stays, ``10.0 + 5.0`` where it moves."""
    before, after = format_number(old), format_number(new)
    if before == after:
        return before
    step = round(float(after) - float(before), DECIMALS)
    return f"{before} {'+' if step > 0 else '-'} {format_number(abs(step))}"


def _surface_line(name: str, old: Surface, new: Surface) -> str:
    args = ", ".join(f"{k}={change_value(v, getattr(new, k))}" for k, v in parameters(old).items())
    return f"{name} = openmc.{type(old).__name__}({args})"


def change_answer(part: Script, changed: Mapping[str, Surface]) -> str:
    """The answer that gives the part's surfaces named in ``changed`` their new numbers, by surface number.

    Raises:
        ValueError: a name is not a surface of the part, or a new surface is of another type than the old.
    """
    names = sorted(changed, key=lambda n: int(n[1:]))
    lines = [f"{CHANGE_PREFIX} {' '.join(names)}"]
    for name in names:
        old = part.names.get(name)
        if old is None or type(old) is not type(changed[name]):
            raise ValueError(f"{name} is not a surface of the part of the type {type(changed[name]).__name__}")
        lines.append(_surface_line(name, old, changed[name]))
    return "\n".join(lines) + "\n"


def surface_changes(before: Script, after: Script) -> dict[str, Surface] | None:
    """The surfaces to change that turn ``before`` into ``after``, when that is all that differs, else None.

    Both scripts are read from canonical text (surfaces named in order of first use), so two parts
    whose cells use the same half-spaces of the same names, and whose surfaces differ only in their
    numbers, are one part with surfaces moved. None also when nothing differs.
    """
    if len(before.cells) != len(after.cells) or before.names.keys() != after.names.keys():
        return None
    name_of = [{s: n for n, s in script.names.items()} for script in (before, after)]
    for a, b in zip(before.cells, after.cells):
        if [(name_of[0][h.surface], h.sense) for h in a.halfspaces] != [
            (name_of[1][h.surface], h.sense) for h in b.halfspaces
        ]:
            return None
    changed = {}
    for name, old in before.names.items():
        new = after.names[name]
        if type(new) is not type(old):
            return None
        if any(format_number(v) != format_number(getattr(new, k)) for k, v in parameters(old).items()):
            changed[name] = new
    return changed or None


_NUMBER = r"-?\d+(?:\.\d+)?"
_VALUE = re.compile(rf"({_NUMBER})(?: ([+-]) (\d+(?:\.\d+)?))?", re.ASCII)  # ASCII: no other script's digits
_CHANGED_SURFACE = re.compile(r"(S[1-9][0-9]*) = openmc\.(\w+)\((.*)\)", re.ASCII)


def read_change_line(line: str, part: Script) -> tuple[str, ...]:
    """The surface names a change line names, in its order (untrusted text: parsed, checked).

    Raises:
        ScriptError: it is no change line, names no surface, something other than a surface of the
            part, or a surface twice.
    """
    line = line.rstrip("\n")
    if not line.startswith(CHANGE_PREFIX):
        raise ScriptError(f"a change starts with {CHANGE_PREFIX!r}, not {abridged(repr(line))}", 1, 1)
    words = line[len(CHANGE_PREFIX) :].split()
    if not words:
        raise ScriptError("the change line names no surface", 1, 1)
    for word in words:
        if not SURFACE_NAME.fullmatch(word) or word not in part.names:
            raise ScriptError(f"the change line names {abridged(repr(word))}, not a surface of the part", 1, 1)
    if len(set(words)) != len(words):
        raise ScriptError("the change line names a surface twice", 1, 1)
    return tuple(words)


def _changed_surface(line: str, number: int, name: str, old: Surface) -> Surface:
    """The surface a change's line writes: ``name`` again, of its type, each number as ``a``, ``a + b`` or ``a - b``."""
    match = _CHANGED_SURFACE.fullmatch(line)
    kind = type(old).__name__
    if match is None or match[1] != name or match[2] != kind:
        raise ScriptError(
            f"line {number} must write {name} again as openmc.{kind}(...), not {abridged(repr(line))}", number, 1
        )
    args = match[3].split(", ")
    keywords = list(parameters(old))
    plain = []
    for keyword, arg in zip(keywords, args):
        key, _, value = arg.partition("=")
        found = _VALUE.fullmatch(value)
        if key != keyword or found is None:
            raise ScriptError(
                f"line {number}: write {keyword}=<number>, or <number> + <number>, not {abridged(repr(arg))}", number, 1
            )
        x = float(found[1]) + (float(found[3]) if found[2] == "+" else -float(found[3]) if found[2] else 0.0)
        plain.append(f"{keyword}={format_number(x)}")
    if len(args) != len(keywords):
        raise ScriptError(f"line {number}: openmc.{kind} takes {', '.join(keywords)}", number, 1)
    read = read_completion(f"{name} = openmc.{kind}({', '.join(plain)})\n", Script(()), begun=True)
    return read.names[name]


@dataclass(frozen=True)
class EditAnswer:
    """An edit's answer, read against its part.

    Attributes:
        removed: the 0-based indices of the part's cells it removes, ascending (for a change: the
            cells that use a changed surface).
        kept: the part's other cells, in order: the context the added cells continue.
        added: the cells it adds (``names``: every surface name in scope, the part's and the new; for
            a change, the removed cells with their surfaces changed).
        changed: the names of the surfaces a change gives new numbers (empty for a remove answer).
    """

    removed: tuple[int, ...]
    kept: Script
    added: Script
    changed: tuple[str, ...] = ()

    @property
    def cells(self) -> tuple[Cell, ...]:
        """The part after the edit: the kept cells, then the added ones."""
        return self.kept.cells + self.added.cells


def kept_context(part: Script, removed: Sequence[int]) -> Script:
    """The part's cells but ``removed``, under the part's surface names: what added cells continue."""
    gone = set(removed)
    return Script(tuple(c for i, c in enumerate(part.cells) if i not in gone), names=part.names)


def _read_change(text: str, part: Script) -> EditAnswer:
    first, *lines = text.rstrip("\n").split("\n")
    names = read_change_line(first, part)
    if len(lines) != len(names):
        raise ScriptError(f"the change names {len(names)} surfaces and writes {len(lines)} lines", 1, 1)
    new = {
        part.names[n]: _changed_surface(line, i, n, part.names[n]) for i, (n, line) in enumerate(zip(names, lines), 2)
    }
    removed = tuple(i for i, c in enumerate(part.cells) if any(h.surface in new for h in c.halfspaces))
    moved = tuple(part.cells[i].with_surfaces(new) for i in removed)
    names_after = {n: new.get(s, s) for n, s in part.names.items()}
    return EditAnswer(removed, kept_context(part, removed), Script(moved, names=names_after), names)


def read_edit_answer(text: str, part: Script) -> EditAnswer:
    """Read an edit's answer (untrusted model output) against ``part`` (read from the prompt's script).

    Raises:
        ScriptError: the remove or change line, the added cells or the changed surfaces do not read
            (see :func:`read_remove_line`, :func:`read_change_line` and
            :func:`~csgpt.script.reader.read_completion`).
    """
    if text.startswith(CHANGE_PREFIX):
        return _read_change(text, part)
    first, _, rest = text.partition("\n")
    removed = read_remove_line(first, len(part.cells))
    kept = kept_context(part, removed)
    added = read_completion(rest, kept, begun=True) if rest.strip() else Script((), names=part.names)
    return EditAnswer(removed, kept, added)
