"""Parts the page can open: bundled examples, uploaded scripts (parsed, never run) and STEP files.

Every part is checked exactly first (:func:`csgpt.cad.checks.check_cells`): a part with an
unbounded or empty cell, or with cells that overlap, is refused with what is wrong, since no
completion of it could pass the checks. It is then brought to the script format's canonical form
(written and read back by :func:`csgpt.script.canonical_script`), so the surface names the page
shows are the names the completion sees. A script's ``# reuse:`` and ``# text:`` lines, if it has them, become
the page's first picks and text. A STEP file is converted by :mod:`csgpt.convert` in a worker
process under a time limit, in a temporary folder of the server's own; nothing a request names
is ever used as a path.
"""

from __future__ import annotations

import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

from csgpt.cad.checks import check_cells
from csgpt.complete.inputs import first_cells
from csgpt.convert.convert import ConvertOptions
from csgpt.convert.isolated import SINGLE_FILE
from csgpt.csg import tolerances
from csgpt.csg.cells import Cell
from csgpt.csg.volume import is_bounded
from csgpt.errors import CsgptError
from csgpt.examples import EXAMPLES
from csgpt.script import Limits, Script, canonical_script, read_script
from csgpt.serve.jobs import Report

__all__ = [
    "InvalidPart",
    "LoadedPart",
    "UploadLimits",
    "display_name",
    "example_part",
    "examples",
    "is_step",
    "part_problems",
    "script_part",
    "step_part",
]


@dataclass(frozen=True)
class UploadLimits:
    """The largest uploads the server accepts.

    Attributes:
        script_bytes: a script (the reader's own limit is in characters: :class:`csgpt.script.Limits`).
        step_bytes: a STEP file.
    """

    script_bytes: int = Limits().max_chars
    step_bytes: int = 20_000_000


class InvalidPart(CsgptError):
    """A part that the exact checks find invalid: an unbounded or empty cell, or cells that overlap.

    Attributes:
        name: the part's name.
        problems: what is wrong, one phrase each (cells named ``C1``, ``C2``... in part order).
    """

    def __init__(self, name: str, problems: list[str]) -> None:
        self.name, self.problems = name, tuple(problems)
        super().__init__(f"{name}: the part is not valid: {'; '.join(problems)}; fix the part before completing it")


def part_problems(cells: tuple[Cell, ...]) -> list[str]:
    """What the exact checks find wrong with the cells (empty when nothing): unbounded, empty, overlapping.

    Raises:
        CsgptError: the checks cannot judge the part (a surface kind they do not handle, a kernel failure).
    """
    unbounded = [f"C{i + 1}" for i, cell in enumerate(cells) if not is_bounded(cell)]
    if unbounded:  # the other checks measure volumes, which an unbounded cell has none of
        return [f"{_cells(unbounded)} unbounded: only finite parts can be shown"]
    check = check_cells(cells)  # the core's checks: is_bounded above refuses general cylinders
    problems = []
    empty = [f"C{i + 1}" for i, v in enumerate(check.volumes) if v <= tolerances.VOLUME]
    if empty:
        problems.append(f"{_cells(empty)} empty (no volume)")
    for (i, j), volume in list(check.overlaps.items())[:10]:
        problems.append(f"cells C{i + 1} and C{j + 1} overlap ({volume:.6g} mm^3 shared)")
    if len(check.overlaps) > 10:
        problems.append(f"and {len(check.overlaps) - 10} more overlapping pairs")
    return problems


def _cells(names: list[str]) -> str:
    shown = ", ".join(names[:10]) + (f" and {len(names) - 10} more" if len(names) > 10 else "")
    return f"cell {shown} is" if len(names) == 1 else f"cells {shown} are"


@dataclass(frozen=True)
class LoadedPart:
    """A part in canonical form, ready to be shown and completed.

    Attributes:
        name: what the page calls it (never a path).
        script: the part, read from ``text``; its ``names`` are the canonical surface names.
        text: the canonical script, without reuse or text lines.
        picked: surfaces the source's reuse line named, by canonical name.
        note: the source's text line, if any.
    """

    name: str
    script: Script
    text: str
    picked: tuple[str, ...] = ()
    note: str | None = None


def display_name(name: str | None, default: str) -> str:
    """A short name to show (never a path): letters, digits and ``._ -()+`` only, at most 80 characters."""
    cleaned = re.sub(r"[^A-Za-z0-9._ ()+-]+", "_", name or "").strip(" ._")[:80]
    return cleaned or default


def examples() -> list[dict[str, object]]:
    """The bundled example parts: name, number of cells, one line about each."""
    out: list[dict[str, object]] = []
    for name, build in EXAMPLES.items():
        out.append({"name": name, "cells": len(build()), "about": (build.__doc__ or "").strip().splitlines()[0]})
    return out


def _canonical(script: Script, name: str) -> LoadedPart:
    """The part written in canonical form and read back, once the exact checks find it valid.

    Raises:
        InvalidPart: a cell is unbounded or empty, or two cells overlap.
        CsgptError: the checks cannot judge the part.
    """
    problems = part_problems(script.cells)
    if problems:
        raise InvalidPart(name, problems)
    canonical, text = canonical_script(script.cells, source=name)
    by_surface = {s: n for n, s in canonical.names.items()}  # the writer names each surface once
    picked = tuple(dict.fromkeys(by_surface[s] for s in script.reuse if s in by_surface))
    return LoadedPart(name, canonical, text, picked, script.text)


def example_part(name: str, cells: int | None = None) -> LoadedPart:
    """A bundled example, or its first ``cells`` cells.

    Raises:
        CsgptError: no example of that name, or a cell count out of range.
    """
    build = EXAMPLES.get(name)
    if build is None:
        raise CsgptError(f"no example named {name!r}; the examples are {', '.join(EXAMPLES)}")
    part = build()
    count = len(part) if cells is None else cells
    shown = name if count == len(part) else f"{name} (first {count} of {len(part)} cells)"
    return _canonical(first_cells(Script(part.cells), count, f"example {name}"), shown)


def script_part(text: str, name: str = "script") -> LoadedPart:
    """A part from a script's text, read by the safe reader (never executed).

    Raises:
        ScriptError: the reader refused the text; the message names line and column.
        CsgptError: a cell is unbounded.
    """
    return _canonical(read_script(text, name), name)


def is_step(data: bytes) -> bool:
    """Whether the bytes look like a STEP file (ISO 10303-21), whatever the upload was called."""
    return data.lstrip(b"\xef\xbb\xbf \t\r\n")[:13].upper() == b"ISO-10303-21;"


def step_part(data: bytes, name: str, report: Report, options: ConvertOptions = SINGLE_FILE) -> LoadedPart:
    """A part from the bytes of a STEP file, converted and verified as ``csgpt convert`` does.

    The part is moved so that its bounding box starts at the origin, as the training parts were.

    Raises:
        CsgptError: FreeCAD or GEOUNED is missing, or the file was rejected (with the converter's reason).
    """
    from csgpt.convert.isolated import convert_isolated
    from csgpt.dataset.canonical import at_origin

    with tempfile.TemporaryDirectory(prefix="csgpt-serve-") as tmp:
        source = Path(tmp) / "upload.step"
        source.write_bytes(data)
        report("converting the STEP file with GEOUNED (up to a few minutes)", None)
        cells = convert_isolated(source, name, options)
    return _canonical(Script(at_origin(cells)), name)
