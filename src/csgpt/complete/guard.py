"""Steering a cell line as it is written, so that the cell can still become sound.

The grammar (:mod:`csgpt.complete.grammar`) cannot see values; this guard can. Before each token
of a cell line it reads the half-spaces written so far and forbids the tokens that would make
the cell unsound for good, or close it before it is sound. It only ever forbids: what the model
may still write keeps the model's own probabilities.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from typing import Any

from csgpt.complete.verdict import cell_fault
from csgpt.csg import tolerances
from csgpt.csg.aligned import Box, axis_box
from csgpt.csg.cells import Cell, Halfspace, Sense
from csgpt.csg.surfaces import AxisCylinder, AxisPlane, Surface
from csgpt.errors import CsgptError, ScriptError
from csgpt.script import Script, read_completion
from csgpt.script.lines import OPEN_CELL_LINE, REFERENCE

__all__ = ["CellTokens", "ReferenceGuard"]


class CellTokens:
    """The tokens a guard steers with: single digits, the tokens that end a reference, and those
    that begin the next one with its sign (`` & +S``, `` & -S``)."""

    def __init__(self, tokenizer: Any) -> None:
        pieces = {t: tokenizer.decode([t]) for t in range(len(tokenizer))}
        self.digits = {p: t for t, p in pieces.items() if len(p) == 1 and p.isdigit()}
        self.closers = [t for t, p in pieces.items() if p.startswith(")")]
        self.enders = self.closers + [t for t, p in pieces.items() if p.startswith(" &")]
        self.signs = {
            sign: [t for t, p in pieces.items() if p.startswith(" &") and p.endswith(f"{sign}S")] for sign in "+-"
        }


class ReferenceGuard:
    """The guard of the cells being written (:data:`csgpt.complete.sampling.CellGuard`).

    Where a cell line stands at a reference (``+S`` or ``-S`` and the digits so far), it forbids
    the digits that lead only to half-spaces that may not follow (see :func:`_cuts`: written
    already, emptying the cell's bounding box, or a plane that cuts nothing; ``closed``, the
    input's side of the faces the completion is built on, unless the cell may yet stand beyond
    another of them (see :func:`csgpt.script.reuse.off_side`, which judges it once written); and those after
    which the cell is lost for what its box shows, see :meth:`_may_become_sound`), and ending
    the reference there when its half-space may not; and, looking one reference ahead, the sign
    tokens after which no half-space may follow. Where the cell could close, it forbids closing
    while the cell is unbounded or overlaps a cell before it, since more half-spaces may still
    bound it or cut the overlap away; and it forbids ending the reference at all when the cell
    would then be empty or, bounded and clear, touch no cell before it, since more half-spaces
    only make a cell smaller. (An unbounded cell empty for want of room between its cylinders
    is found out once it is bounded.) Where the checks cannot judge the cell (the CAD kernel
    fails on it), it forbids nothing: the cell is judged again once written, and rejected then
    if it still cannot be.
    """

    def __init__(
        self,
        tokens: CellTokens,
        context: Script,
        prefixes: Sequence[str],
        before: Sequence[tuple[Cell, ...]],
        closed: Collection[Halfspace] = frozenset(),
    ) -> None:
        self.tokens, self.context, self.prefixes, self.before = tokens, context, prefixes, before
        self.closed = frozenset(closed)
        self._names: dict[tuple[int, str], dict[str, Surface]] = {}
        self._live: dict[tuple[int, str, str, str], set[str]] = {}  # (row, head, refs, sign): see _live_after
        self._boxes: dict[int, list[tuple[Box, bool]] | None] = {}  # by row: see _before_boxes

    def names(self, row: int, head: str) -> dict[str, Surface]:
        """The surfaces in scope after the step's whole lines, by number."""
        key = (row, head)
        if key not in self._names:
            try:
                names = read_completion(self.prefixes[row] + head, self.context, begun=True).names
            except ScriptError:
                names = {}
            self._names[key] = {n[1:]: s for n, s in names.items()}
        return self._names[key]

    def __call__(self, row: int, step: str) -> list[int]:
        head, _, line = step.rpartition("\n")
        at = OPEN_CELL_LINE.fullmatch(line)
        if at is None:
            return []
        names = self.names(row, head + "\n" if head else "")
        try:
            written = [Halfspace(names[n], _sense(sign)) for sign, n in REFERENCE.findall(at["refs"])]
        except KeyError:
            return []
        sign, digits = at["sign"], at["digits"]
        live = self._live_after(row, head, at["refs"], tuple(written), sign, names)
        forbid = [t for d, t in self.tokens.digits.items() if not any(n.startswith(digits + d) for n in live)]
        if digits in names:
            new = Halfspace(names[digits], _sense(sign))
            ending = self._ending(row, (*written, new), digits in live)
            forbid += ending
            if not ending:  # one reference ahead: a sign that no half-space may follow cannot be written
                refs = f"{at['refs']}{sign}S{digits} & "
                for next_sign, tokens in self.tokens.signs.items():
                    if not self._live_after(row, head, refs, (*written, new), next_sign, names):
                        forbid += tokens
        return forbid

    def _live_after(
        self, row: int, head: str, refs: str, written: tuple[Halfspace, ...], sign: str, names: dict[str, Surface]
    ) -> set[str]:
        """The surface numbers whose half-space on the side ``sign`` may follow ``written``.

        It must not be closed, must cut (see :func:`_cuts`) and must leave a cell that may still
        become sound (see :meth:`_may_become_sound`).
        """
        key = (row, head, refs, sign)
        if key not in self._live:
            sense = _sense(sign)
            surfaces = tuple(names.values())
            box_before = _box(written)
            live = set()
            for n, s in names.items():
                new = Halfspace(s, sense)
                if new in written or -new in written or self._shut(new, written):
                    continue
                after = (*written, new)
                box = _box(after)
                if _cuts(new, box, box_before) and self._may_become_sound(row, after, box, surfaces):
                    live.add(n)
            self._live[key] = live
        return self._live[key]

    def _shut(self, new: Halfspace, written: tuple[Halfspace, ...]) -> bool:
        """Whether ``new`` is the input's side of a face that the cell may no longer take as a bound:
        it has taken the input's side of every other face, so it can stand beyond none of them."""
        return new in self.closed and all(h in written for h in self.closed if h != new)

    def _may_become_sound(
        self, row: int, halfspaces: tuple[Halfspace, ...], box: Box | None, surfaces: Sequence[Surface]
    ) -> bool:
        """Whether a cell within these half-spaces (``box`` its box, see :func:`_box`), cut further
        by more of ``surfaces``, could be sound.

        Judged by boxes: more half-spaces only make a cell smaller, and a cell lies within its
        box. So the cell is lost when its box meets the box of no cell before it over an area
        (it could touch none), when its box lies within a cell before it that is a box (it
        would overlap that cell whatever it becomes), or when a side of its box is open that
        no surface it has not used could close (it would stay unbounded).
        """
        if box is None:
            return True
        before = self._before_boxes(row)
        if before is not None:
            if not any(_meet_over_an_area(box, other) for other, _ in before):
                return False
            if any(exact and _within(box, other) for other, exact in before):
                return False
        return _may_be_closed(halfspaces, box, surfaces)

    def _before_boxes(self, row: int) -> list[tuple[Box, bool]] | None:
        """The boxes of the cells before the row's step, each with whether the cell is its box
        (planes only); None when one of them has a surface that boxes do not bound."""
        if row not in self._boxes:
            before = self.before[row]
            exact = [all(isinstance(h.surface, AxisPlane) for h in c.halfspaces) for c in before]
            ok = all(c.core_supported for c in before)
            self._boxes[row] = list(zip([axis_box(c) for c in before], exact)) if ok else None
        return self._boxes[row]

    def _ending(self, row: int, halfspaces: tuple[Halfspace, ...], live: bool) -> list[int]:
        """The tokens to forbid that would end the reference just written: none, the closers, or all."""
        if not live:
            return self.tokens.enders
        cell = Cell(halfspaces)
        try:
            fault = cell_fault(cell, self.before[row])
        except CsgptError:  # a kernel failure on this cell: no reason to forbid anything
            return []
        if fault is None:
            return []
        if fault.kind in ("overlap", "unbounded"):
            return self.tokens.closers
        return self.tokens.enders


def _may_be_closed(halfspaces: tuple[Halfspace, ...], box: Box, surfaces: Sequence[Surface]) -> bool:
    """Whether each side of the cell's box still open could be closed by a surface it has not used.

    A cell line defines no surface, so the step's surfaces are all there is: a side that none of
    them can close leaves the cell unbounded for good. (A cell with a tilted or general surface
    is not judged: its box does not show what those close.)
    """
    if not all(isinstance(h.surface, (AxisPlane, AxisCylinder)) for h in halfspaces):
        return True
    used = {h.surface for h in halfspaces}
    left = [s for s in surfaces if s not in used]
    for axis, (lo, hi) in enumerate(box):
        if lo == -math.inf and not any(_closes(s, axis, below=hi) for s in left):
            return False
        if hi == math.inf and not any(_closes(s, axis, above=lo) for s in left):
            return False
    return True


def _closes(surface: Surface, axis: int, below: float = math.inf, above: float = -math.inf) -> bool:
    """Whether ``surface`` could close a box's open side on ``axis``: the lower one of a box
    reaching up to ``below``, or the upper one of a box from ``above``."""
    if isinstance(surface, AxisPlane):
        return surface.axis == axis and above < surface.offset < below
    if isinstance(surface, AxisCylinder):
        return surface.axis != axis  # its inside bounds both other axes
    return True  # a tilted plane or a general cylinder may close any side


def _within(a: Box, b: Box) -> bool:
    """Whether box ``a`` lies within box ``b``."""
    return all(
        b_lo - tolerances.LENGTH <= a_lo and a_hi <= b_hi + tolerances.LENGTH
        for (a_lo, a_hi), (b_lo, b_hi) in zip(a, b)
    )


def _meet_over_an_area(a: Box, b: Box) -> bool:
    """Whether two boxes share a patch of positive area: overlapping along two axes, touching along the third."""
    overlaps = [min(a_hi, b_hi) - max(a_lo, b_lo) for (a_lo, a_hi), (b_lo, b_hi) in zip(a, b)]
    return all(o >= -tolerances.LENGTH for o in overlaps) and sum(o > 0 for o in overlaps) >= 2


def _sense(sign: str) -> Sense:
    return 1 if sign == "+" else -1


def _box(halfspaces: tuple[Halfspace, ...]) -> Box | None:
    """The box of the cell of these half-spaces' planes and inside cylinders; None for no
    half-space, or for a cell the core does not read (its box would say nothing)."""
    if not halfspaces:
        return None
    cell = Cell(halfspaces)
    return axis_box(cell) if cell.core_supported else None


def _cuts(new: Halfspace, box: Box | None, box_before: Box | None) -> bool:
    """Whether ``new``, a surface not yet written in the cell, leaves something and cuts something.

    ``box`` is the cell's box with ``new``, ``box_before`` without it (see :func:`_box`). A
    half-space that leaves the box empty, and a plane that does not cut it, are refused; one
    that starts the cell, or one whose box says nothing, is not.
    """
    if box is None or box_before is None:
        return True
    if any(hi - lo <= 0 for lo, hi in box):
        return False
    return not isinstance(new.surface, AxisPlane) or box != box_before
