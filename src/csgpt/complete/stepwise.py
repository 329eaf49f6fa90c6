"""Sampling candidates cell by cell, each cell checked as soon as it is written.

The paper samples whole completions and keeps those that pass the checks; with a small model
most candidates fail for one bad cell. Here every candidate is grown one step at a time (the
surfaces it defines and the cell that follows them): the step's cell must be bounded and
non-empty, clear of every cell before it and touching one of them (as every cell of a
training ordering touches one placed before it, see :mod:`csgpt.dataset.orderings`). A guard
steers the cell line as it is written (:class:`_Guard`). A step that fails is drawn again from
where the candidate stood; a candidate may not end while it leaves a reuse surface unused. A
candidate whose steps fail :data:`STUCK` times in a row ends there when it may (the end marker
is then its only choice), and else goes back one cell. So a candidate that ends has passed every
check by construction; one that used up its redraws comes back as written up to its last
rejected cell, one that used up its tokens as far as it got.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from csgpt.complete.model import LoadedModel
from csgpt.complete.sampling import FREE, NOT_YET, NOW, Sample, sample_completions
from csgpt.complete.verdict import cell_fault
from csgpt.csg.aligned import axis_box
from csgpt.csg.cells import Cell, Halfspace, Sense
from csgpt.csg.surfaces import AxisPlane, Surface
from csgpt.errors import ScriptError
from csgpt.script import Script, read_completion

__all__ = ["Grown", "grow_candidates"]

ROUND_SEED_STEP = 7919  # each round's seed: seed + step * round
STUCK = 4  # steps rejected one after the other before a candidate ends (if it may) or goes back a cell


@dataclass
class Grown:
    """One candidate grown cell by cell.

    Attributes:
        sample: its text so far (or in full, when ``sample.finished``).
        cells: its cells so far, each of which passed the checks.
        redraws: how many of its steps the checks rejected and were drawn again.
        gave_up: why it stopped without ending, if it did (``sample`` then ends with the rejected
            step, or where the token limit cut it).
        misses: steps rejected one after the other since its last cell.
        earlier: the states it had before each of its cells, to go back to.
        end_allowed: whether its cells use every reuse surface, so that it may end.
        end_now: whether its next step is its end.
    """

    sample: Sample
    cells: tuple[Cell, ...] = ()
    redraws: int = 0
    gave_up: str | None = None
    misses: int = 0
    earlier: list[tuple[Sample, tuple[Cell, ...]]] = field(default_factory=list)
    end_allowed: bool = False
    end_now: bool = False

    @property
    def growing(self) -> bool:
        return not self.sample.finished and self.gave_up is None

    @property
    def whole(self) -> bool:
        """Whether its text is a whole completion: ended by the model, or stopped after a cell line."""
        return self.sample.finished or _ends_with_cell(self.sample.text)

    def accept(self, sample: Sample, cells: tuple[Cell, ...]) -> None:
        self.earlier.append((self.sample, self.cells))
        self.sample, self.cells, self.misses = sample, cells, 0

    def reject(self, sample: Sample, problem: str, redraws: int, done: bool) -> None:
        """Count a rejected step; give up past ``redraws`` (or when ``done``); when stuck, end or go back a cell."""
        self.redraws += 1
        self.misses += 1
        if self.redraws > redraws or done:
            self.gave_up, self.sample = f"{self.redraws} cells rejected, the last because {problem}", sample
        elif self.misses >= STUCK and self.cells and self.end_allowed:
            self.end_now = True
        elif self.misses >= STUCK and self.earlier:
            self.sample, self.cells = self.earlier.pop()
            self.misses = 0


def _step_problem(text: str, context: Script) -> tuple[str | None, Script | None]:
    """Why the last cell of ``text`` (a completion of ``context`` ending with a cell line) is unsound, or None."""
    try:
        script = read_completion(text, context)
    except ScriptError as e:
        return f"it does not parse: {e.reason}", None
    *before, cell = context.cells + script.cells
    fault = cell_fault(cell, before)
    return (str(fault) if fault else None), script


_CELL_LINE = re.compile(r"C\d+ = openmc\.Cell\(region=(?P<refs>(?:[+-]S\d+ & )*)(?P<sign>[+-])S(?P<digits>\d*)")
_REF = re.compile(r"([+-])S(\d+)")


class _CellTokens:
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


class _Guard:
    """The guard of the cells being written (:data:`csgpt.complete.sampling.CellGuard`).

    Where a cell line stands at a reference (``+S`` or ``-S`` and the digits so far), it forbids
    the digits that lead only to half-spaces that may not follow (see :func:`_cuts`: written
    already, emptying the cell's bounding box, or a plane that cuts nothing), and ending the
    reference there when its half-space may not; and, looking one reference ahead, the sign
    tokens after which no half-space may follow. Where the cell could close,
    it forbids closing while the cell is unbounded or overlaps a cell before it, since more
    half-spaces may still bound it or cut the overlap away; and it forbids ending the reference
    at all when the cell would then be empty or, bounded and clear, touch no cell before it,
    since more half-spaces only make a cell smaller. (An unbounded cell empty for want of room
    between its cylinders is found out once it is bounded.)
    """

    def __init__(
        self,
        tokens: _CellTokens,
        context: Script,
        prefixes: Sequence[str],
        before: Sequence[tuple[Cell, ...]],
    ) -> None:
        self.tokens, self.context, self.prefixes, self.before = tokens, context, prefixes, before
        self._names: dict[tuple[int, str], dict[str, Surface]] = {}
        self._live: dict[tuple[int, str, str, str], set[str]] = {}  # (row, head, refs, sign): see _live_after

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
        at = _CELL_LINE.fullmatch(line)
        if at is None:
            return []
        names = self.names(row, head + "\n" if head else "")
        try:
            written = [Halfspace(names[n], _sense(sign)) for sign, n in _REF.findall(at["refs"])]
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
        """The surface numbers whose half-space on the side ``sign`` may follow ``written`` (see :func:`_cuts`)."""
        key = (row, head, refs, sign)
        if key not in self._live:
            sense = _sense(sign)
            self._live[key] = {n for n, s in names.items() if _cuts(written, Halfspace(s, sense))}
        return self._live[key]

    def _ending(self, row: int, halfspaces: tuple[Halfspace, ...], live: bool) -> list[int]:
        """The tokens to forbid that would end the reference just written: none, the closers, or all."""
        if not live:
            return self.tokens.enders
        cell = Cell(halfspaces)
        fault = cell_fault(cell, self.before[row])
        if fault is None:
            return []
        if fault.kind in ("overlap", "unbounded"):
            return self.tokens.closers
        return self.tokens.enders


def _sense(sign: str) -> Sense:
    return 1 if sign == "+" else -1


def _cuts(written: tuple[Halfspace, ...], new: Halfspace) -> bool:
    """Whether ``new`` may follow ``written`` in a cell: it is new, and it leaves something and cuts something.

    A surface already written (on either side), a half-space that leaves the bounding box of
    the planes and inside cylinders empty, and a plane that does not cut that box are refused.
    """
    if new in written or -new in written:
        return False
    if not written:
        return True
    before, after = Cell(written), Cell((*written, new))
    if not after.is_axis_aligned:
        return True
    box = axis_box(after)
    if any(hi - lo <= 0 for lo, hi in box):
        return False
    return not isinstance(new.surface, AxisPlane) or box != axis_box(before)


def _uses_all(cells: Sequence[Cell], reuse: Sequence[Surface]) -> bool:
    used = {s for c in cells for s in c.surfaces}
    return all(s in used for s in reuse)


def grow_candidates(
    loaded: LoadedModel,
    prompt_ids: Sequence[int],
    context: Script,
    reuse: Sequence[Surface],
    *,
    num: int,
    temperature: float,
    max_new_tokens: int,
    seed: int,
    grammar: object | None,
    redraws: int,
    progress: Callable[[str], None] | None = None,
) -> list[Grown]:
    """Grow ``num`` candidates (one, greedy, at temperature 0) cell by cell.

    Args:
        loaded: the model.
        prompt_ids: the prompt's ids.
        context: the input part, as prompted.
        reuse: the surfaces a candidate must use before it may end.
        num: candidates.
        temperature: sampling temperature (0: greedy; a rejected greedy step is not drawn again).
        max_new_tokens: the most tokens of a candidate.
        seed: seed of the sampling.
        grammar: a compiled grammar, or None.
        redraws: how many rejected steps a candidate may draw again before it gives up.
        progress: called with a short line each round.
    """
    say = progress or (lambda _: None)
    tokens = _CellTokens(loaded.tokenizer)
    rows = [Grown(Sample((), (), (), 0.0, False)) for _ in range(1 if temperature == 0 else num)]
    round = 0
    while any(r.growing for r in rows):
        growing = [rows[i] for i, r in enumerate(rows) if r.growing]
        say(f"round {round + 1}: {len(growing)} candidates growing")
        guard = _Guard(tokens, context, [r.sample.text for r in growing], [context.cells + r.cells for r in growing])
        for r in growing:
            r.end_allowed = _uses_all(r.cells, reuse)
        samples = sample_completions(
            loaded,
            prompt_ids,
            num=len(growing),
            temperature=temperature,
            max_new_tokens=max_new_tokens,
            seed=seed + ROUND_SEED_STEP * round,
            grammar=grammar,
            prefixes=[r.sample for r in growing],
            stop_after_cell=True,
            endings=[NOW if r.end_now else FREE if r.end_allowed else NOT_YET for r in growing],
            guard=guard,
        )
        round += 1
        for row, sample in zip(growing, samples):
            if sample.finished:
                row.sample = sample
            elif sample.dead:
                row.reject(sample, "its cell could no longer become sound", redraws, temperature == 0)
            elif not _ends_with_cell(sample.text) or len(sample.ids) == len(row.sample.ids):
                row.gave_up, row.sample = "it did not end within the token limit", sample
            else:
                problem, script = _step_problem(sample.text, context)
                if problem is None and script is not None:
                    row.accept(sample, script.cells)
                else:
                    row.reject(sample, problem or "it does not parse", redraws, temperature == 0)
    return rows


def _ends_with_cell(text: str) -> bool:
    return text.endswith("\n") and text.splitlines()[-1].startswith("C")
