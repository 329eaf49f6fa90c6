"""The input of a completion: read, written again as the prompt, and checked before any sampling.

A completion builds on its input, and the checks of a candidate take the input's cells as
sound; so an input whose cells are unbounded, empty or overlapping is refused here, before a
model is loaded, with what is wrong, rather than completed into a part that ``csgpt check`` calls
invalid. The input is written again in the script format (numbers to 6 decimals, surfaces
numbered in order of first use) and read back: that text is the prompt, and a surface the
rewrite changes past reading (a radius rounded to zero) is refused by its name in the input.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from pathlib import Path
from types import MappingProxyType

from csgpt.cad.checks import check_cells
from csgpt.convert.isolated import convert_isolated
from csgpt.csg import tolerances
from csgpt.csg.aligned import bounding_box
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.shapes import box
from csgpt.csg.surfaces import AxisPlane, Surface
from csgpt.dataset.canonical import at_origin
from csgpt.errors import CsgptError, ScriptError, abridged
from csgpt.script import Script, canonical_script, read_script, read_script_file
from csgpt.script.lines import SURFACE_LINE
from csgpt.script.reuse import named_surfaces, undefined_names, unused_surfaces
from csgpt.script.writer import write_script

__all__ = [
    "STEP_SUFFIXES",
    "cells_around",
    "kept_cells",
    "nearest_first",
    "check_input",
    "face_envelope",
    "first_cells",
    "outer_faces",
    "prompted_input",
    "read_input",
    "reuse_surfaces",
    "source_name",
]

STEP_SUFFIXES = (".step", ".stp")
SHOWN_PROBLEMS = 5
"""The most problems of an invalid input that its refusal lists."""


def source_name(source: Script | str | Path) -> str:
    """How messages name the input: its path, or ``<script>`` for text and ``<input>`` for a read script."""
    if isinstance(source, Script):
        return "<input>"
    if isinstance(source, str) and _is_text(source):
        return "<script>"
    return str(source)


def _is_text(source: str) -> bool:
    """Whether a string is script text rather than a path: a script has more than one line."""
    return "\n" in source or "\r" in source


def _converted(path: Path) -> Script:
    return canonical_script(at_origin(convert_isolated(path)), source=str(path))[0]


def read_input(source: Script | str | Path) -> Script:
    """The input part of a completion.

    Args:
        source: a read script; script text (a string of more than one line); or the path of a
            script or of a STEP file (``.step``/``.stp``, converted and moved to the origin).

    Raises:
        CsgptError: the file is missing or a folder, the script does not parse, or the STEP does
            not convert.
    """
    if isinstance(source, Script):
        return source
    if isinstance(source, str) and _is_text(source):
        return read_script(source)
    path = Path(source)
    if path.is_dir():
        raise CsgptError(f"{path} is a folder: give a script (.py) or a STEP file (.step, .stp)")
    if not path.exists():
        raise CsgptError(f"{path}: no such file; give a script (.py) or a STEP file (.step, .stp)")
    if path.suffix.lower() in STEP_SUFFIXES:
        return _converted(path)
    return read_script_file(path)


def _count_checked(script: Script, count: int, what: str) -> None:
    if not 1 <= count <= len(script.cells):
        raise CsgptError(f"{what} has {len(script.cells)} cells: keep 1..{len(script.cells)} of them, not {count}")


def kept_cells(script: Script, indices: Sequence[int]) -> Script:
    """The cells at ``indices``, in the script's order, surfaces keeping their names and the reuse they still have."""
    cells = tuple(script.cells[i] for i in sorted(indices))
    kept = {s for c in cells for s in c.surfaces}
    names = {n: s for n, s in script.names.items() if s in kept}
    return Script(cells, tuple(s for s in script.reuse if s in kept), script.text, MappingProxyType(names))


def first_cells(script: Script, count: int, what: str = "the input") -> Script:
    """The script's first ``count`` cells, its surfaces keeping their names (a part too large to prompt whole).

    The reuse line keeps the surfaces the kept cells still have; ``what`` names the part in the error.

    Raises:
        CsgptError: ``count`` is not within 1 and the number of cells.
    """
    _count_checked(script, count, what)
    return kept_cells(script, range(count))


def cells_around(script: Script, reuse: Sequence[Surface], count: int, what: str = "the input") -> Script:
    """The ``count`` cells nearest the surfaces to build on (the first ``count`` of
    :func:`nearest_first`), one piece, their surfaces keeping their names.

    A real part too large to prompt whole keeps what a completion at those surfaces builds on,
    rather than its first cells.

    Raises:
        CsgptError: ``count`` is not within 1 and the number of cells, no cell is bounded by a
            reuse surface, or the cells cannot be checked.
    """
    _count_checked(script, count, what)
    return kept_cells(script, nearest_first(script, reuse, what)[:count])


def nearest_first(script: Script, reuse: Sequence[Surface], what: str = "the input") -> tuple[int, ...]:
    """The indices of the script's cells joined to the surfaces to build on, nearest first.

    It starts at the first cell bounded by a ``reuse`` surface and grows by contact, breadth
    first: a cell bounded by a reuse surface before any other, then the nearest in contacts,
    then the first in the script. Any first ``n`` of them are one piece; a prompt cut to fit
    takes a few such prefixes of one order, its contacts found once.

    Raises:
        CsgptError: no cell is bounded by a reuse surface, or the cells cannot be checked.
    """
    import heapq

    wanted = set(reuse)
    seeds = {i for i, c in enumerate(script.cells) if wanted & set(c.surfaces)}
    if not seeds:
        raise CsgptError(f"no cell of {what} is bounded by the reuse surfaces: nothing to keep around them")
    touching: dict[int, set[int]] = {i: set() for i in range(len(script.cells))}
    for i, j in check_cells(script.cells).contacts:
        touching[i].add(j)
        touching[j].add(i)
    first = min(seeds)
    queue, order, seen = [(0, 0, first)], list[int](), {first}
    while queue:
        _, depth, i = heapq.heappop(queue)
        order.append(i)
        for j in touching[i] - seen:
            seen.add(j)
            heapq.heappush(queue, (j not in seeds, depth + 1, j))
    return tuple(order)


def face_envelope(script: Script, reuse: Sequence[Surface], closed: Collection[Halfspace]) -> Script | None:
    """One cell: the box of the input's cells that lie under the faces to build on, those faces its sides.

    The cells under a face are those that take its ``closed`` half-space (the input's side, see
    :func:`csgpt.script.reuse.input_sides`). None unless every reuse surface is a plane with a
    closed side, lying on a side of that box, and no input cell stands on a face: a face inside
    the part, one with cells on part of it (a step's lower level), or a cylinder, has no box of
    its own to stand for the part.
    """
    shut = set(closed)
    under = [c for c in script.cells if shut & set(c.halfspaces)]
    if not under or not all(isinstance(s, AxisPlane) and any(h.surface == s for h in shut) for s in reuse):
        return None
    if any(-h in c.halfspaces for c in script.cells for h in shut):
        return None
    lo, hi = bounding_box(under)
    if any(b - a <= tolerances.LENGTH for a, b in zip(lo, hi)):
        return None
    envelope = box(tuple(lo), tuple(hi))
    sides = {h.surface for h in envelope.halfspaces}
    if not all(s in sides for s in reuse):
        return None
    return Script((envelope,), tuple(reuse), script.text, MappingProxyType({}))


def reuse_surfaces(script: Script, names: Sequence[str] | None) -> tuple[Surface, ...]:
    """The surfaces a completion must use: those named, or the script's reuse line when ``names`` is None.

    Raises:
        CsgptError: no surface is named, or a name is not one of the script's surfaces.
    """
    if names is None:
        if not script.reuse:
            raise CsgptError(_no_reuse(script))
        return script.reuse
    if not names:
        raise CsgptError("give at least one reuse surface: a completion builds on the surfaces it reuses")
    missing = undefined_names(script, names)
    if missing:
        listed = ", ".join(abridged(n) for n in missing[:SHOWN_PROBLEMS])
        more = f" and {len(missing) - SHOWN_PROBLEMS} more" if len(missing) > SHOWN_PROBLEMS else ""
        raise CsgptError(f"reuse surfaces {listed}{more} are not defined by the input (it defines {_span(script)})")
    return named_surfaces(script, names)


_SIDES = ((2, 1, "top"), (2, 0, "bottom"), (0, 0, "-x side"), (0, 1, "+x side"), (1, 0, "-y side"), (1, 1, "+y side"))
"""The faces of a part's box, top first: (axis, 0 for its low end or 1 for its high end, name)."""


def outer_faces(script: Script) -> list[tuple[str, str, str]]:
    """The input's planes that lie on its bounding box, top first: (name, side, ``z = 5``).

    These are faces on the outside of the part, the ones a designer builds on; a STEP file's
    surfaces have only numbers, so a refusal for want of reuse surfaces names these.
    """
    box = bounding_box(script.cells)
    planes = [(n, s) for n, s in script.names.items() if isinstance(s, AxisPlane)]
    return [
        (name, side, f"{'xyz'[axis]} = {plane.offset:g}")
        for axis, end, side in _SIDES
        for name, plane in planes
        if plane.axis == axis and abs(plane.offset - box[end][axis]) <= tolerances.LENGTH
    ]


def _no_reuse(script: Script) -> str:
    """The refusal of an input without a reuse line, naming its outer faces to choose from."""
    refused = "the input has no reuse line: name the surfaces to build on with --reuse"
    faces = outer_faces(script)
    if not faces:
        return f"{refused} S2,S6 (its surfaces are {_span(script)})"
    name, side, _ = faces[0]
    listed = ", ".join(f"{n} {s} ({where})" for n, s, where in faces)
    return (
        f"{refused}, for example --reuse {name} to build on its {side} face; its outer faces are {listed} "
        f"(all its surfaces: {_span(script)}; `csgpt serve` picks them with the mouse)"
    )


def _span(script: Script) -> str:
    return f"S1..S{len(script.names)}" if script.names else "none"


def prompted_input(script: Script, reuse: tuple[Surface, ...], source: str) -> tuple[Script, str]:
    """The input as the prompt writes it, read back, and that text.

    Raises:
        CsgptError: a reuse surface is used by no cell, or the rewritten input does not read
            back (a number the format's 6 decimals change too much); the error names ``source``.
    """
    unused = unused_surfaces(script.cells, reuse)
    idle = [n for n, s in script.names.items() if s in unused]
    if idle:
        raise CsgptError(f"reuse surfaces {', '.join(idle)} are defined but no cell of the input uses them")
    try:
        return canonical_script(script.cells, reuse, f"{source} (written again)")
    except ScriptError as e:
        raise CsgptError(_rewrite_refused(script, reuse, e, source)) from None


def _rewrite_refused(script: Script, reuse: tuple[Surface, ...], error: ScriptError, source: str) -> str:
    """Why the rewritten input does not read back, naming the surface by its name in the input."""
    text = write_script(script.cells, reuse)
    lines = text.splitlines()
    line = lines[error.line - 1] if 0 < error.line <= len(lines) else ""
    m = SURFACE_LINE.match(line)
    if m is None:
        return f"{source}: the input, written again in the script format, is refused: {error.reason} (`{line}`)"
    order = list(dict.fromkeys(s for c in script.cells for s in c.surfaces))
    names = {s: n for n, s in script.names.items()}
    name = names.get(order[int(m.group(1)) - 1], f"S{m.group(1)}")
    return (
        f"{source}: surface {name} does not keep its meaning at the script format's 6 decimals: written "
        f"again as `{line}`, {error.reason}; give its numbers so that 6 decimals hold them"
    )


def check_input(cells: Sequence[Cell], source: str) -> None:
    """Refuse an input part whose cells are unbounded, empty, overlapping or not one piece.

    A part in pieces is refused too: its pieces would stay apart however the completion joins one
    of them (and `csgpt check` calls such a part invalid).

    Raises:
        CsgptError: the cells are not a valid part, or cannot be checked; the error lists what is
            wrong (cells numbered as in the prompt) and names ``source``.
    """
    try:
        report = check_cells(cells)
    except CsgptError as e:
        raise CsgptError(f"{source}: the input's cells cannot be checked ({e}); fix the input first") from None
    problems = [f"C{i + 1} is unbounded" for i, bounded in enumerate(report.bounded) if not bounded]
    problems += [
        f"C{i + 1} is empty"
        for i, (bounded, volume) in enumerate(zip(report.bounded, report.volumes))
        if bounded and volume <= tolerances.VOLUME
    ]
    problems += [f"C{i + 1} and C{j + 1} overlap by {v:.4g} mm^3" for (i, j), v in report.overlaps.items()]
    if not problems and not report.connected:
        pieces = " | ".join(" ".join(f"C{i + 1}" for i in group) for group in report.components[:SHOWN_PROBLEMS])
        problems.append(f"its cells are {len(report.components)} pieces that do not touch ({pieces})")
    if not problems:
        return
    listed = "; ".join(problems[:SHOWN_PROBLEMS])
    more = f" (and {len(problems) - SHOWN_PROBLEMS} more)" if len(problems) > SHOWN_PROBLEMS else ""
    raise CsgptError(
        f"{source}: the input is not a valid part, so nothing can be built on it: {listed}{more}; "
        f"fix the input (`csgpt check` shows its cells) and complete it again"
    )
