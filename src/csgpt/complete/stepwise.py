"""Sampling candidates cell by cell, each cell checked as soon as it is written.

The paper samples whole completions and keeps those that pass the checks; with a small model
most candidates fail for one bad cell. Here every candidate is grown one step at a time (the
surfaces it defines and the cell that follows them): the step's cell must be bounded and
non-empty, clear of every cell before it and touching one of them (as every cell of a
training ordering touches one placed before it, see :mod:`csgpt.dataset.orderings`), and off
the input's side of the faces it is built on, when it is built on them. The cells before it are
the whole input's, when the prompt showed only some of them or a box around them. A guard
steers the cell line as it is written (:mod:`csgpt.complete.guard`). A step that fails is drawn again from
where the candidate stood; a candidate may not end while it leaves a reuse surface unused. A
candidate whose steps fail :data:`STUCK` times in a row ends there when it may (the end marker
is then its only choice), and else goes back one cell. So a candidate that ends has passed every
check by construction; one that used up its redraws comes back as written up to its last
rejected cell, one that used up its tokens as far as it got. A cell that the checks cannot judge
(the CAD kernel fails on it) is rejected like an unsound one, and counted apart; it never ends
the run.

The search has a time limit (:class:`~csgpt.complete.budget.Deadline`), and spends it so:

* a round lasts as long as its slowest candidate, so a step that runs past :data:`STEP_TOKENS`
  tokens without a cell line (surface after surface) is stopped and drawn again;
* a candidate stuck again after going back goes back further: one cell more each time, until
  it has placed more cells than ever before;
* a candidate left without room for another cell within the token limit stops at once (it ends,
  when its cells may end);
* a candidate that gives up, or is stopped by the time limit, whose cells so far use every reuse
  surface comes back ending after its last sound cell: a whole completion that passed every check;
* once a candidate has ended, those already less likely stop: they could not be chosen (with a
  text, once one has ended that has all the text says; built on one face, one that stays on it,
  or once the search has run twice as long as the first took to end, :data:`PATIENCE`; see
  :func:`csgpt.complete.best_of`);
* the deadline is looked at after every decoding step, and once it has passed every candidate
  stops where it stands (see :func:`grow_candidates`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, field
from functools import partial

from csgpt.complete.budget import Deadline, Progress, ProgressCallback
from csgpt.complete.guard import CellTokens, ReferenceGuard
from csgpt.complete.model import LoadedModel
from csgpt.complete.sampling import FREE, NOT_YET, NOW, Sample, sample_completions
from csgpt.complete.verdict import cell_fault, side_problem, under_faces, under_problem
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import Surface
from csgpt.errors import CsgptError, ScriptError
from csgpt.script import Script, read_completion
from csgpt.script.lines import ends_with_cell
from csgpt.script.reuse import off_side, unused_surfaces

__all__ = ["Grown", "grow_candidates"]

ROUND_SEED_STEP = 7919  # each round's seed: seed + step * round
STUCK = 4  # steps rejected one after the other before a candidate ends (if it may) or goes back a cell
PATIENCE = 2.0
"""When no ended candidate is one only a likelier could beat, the search settles for what has
ended once it has run this many times as long as the first candidate took to end (see
:func:`grow_candidates`'s ``enough``)."""
STEP_TOKENS = 256
"""The most tokens of one step (its new surfaces and its cell line): above every step of the
bundled example parts (207 at most, the chamfered block's first cell, with its tilted planes)."""


@dataclass
class Grown:
    """One candidate grown cell by cell.

    Attributes:
        sample: its text so far (or in full, when ``sample.finished``).
        cells: its cells so far, each of which passed the checks.
        redraws: how many of its steps the checks rejected and were drawn again.
        unjudged: how many of those the checks could not judge (the CAD kernel failed on the cell).
        gave_up: why it stopped without ending, if it did (``sample`` then ends with the rejected
            step, or where the token limit cut it).
        misses: steps rejected one after the other since its last cell.
        earlier: the states it had before each of its cells, to go back to.
        end_allowed: whether its cells use every reuse surface, so that it may end.
        end_now: whether its next step is its end.
        backs: how many times it has gone back since it last placed more cells than ever before.
        most_cells: the most cells it has had.
        cut_short: whether it comes back ending after its last sound cell, the end not written
            by the model (it gave up, ran out of time or of room, with every reuse surface used).
    """

    sample: Sample
    cells: tuple[Cell, ...] = ()
    redraws: int = 0
    unjudged: int = 0
    gave_up: str | None = None
    misses: int = 0
    earlier: list[tuple[Sample, tuple[Cell, ...]]] = field(default_factory=list)
    end_allowed: bool = False
    end_now: bool = False
    backs: int = 0
    most_cells: int = 0
    cut_short: bool = False

    @property
    def growing(self) -> bool:
        return not self.sample.finished and self.gave_up is None

    @property
    def whole(self) -> bool:
        """Whether its text is a whole completion: ended by the model, or stopped after a cell line."""
        return self.sample.finished or ends_with_cell(self.sample.text)

    @property
    def step_tokens(self) -> tuple[int, ...]:
        """The tokens of each of its accepted steps."""
        lengths = [len(s.ids) for s, _ in self.earlier] + [len(self.sample.ids)]
        return tuple(b - a for a, b in zip(lengths, lengths[1:]) if b > a)

    @property
    def may_stop_here(self) -> bool:
        """Whether its text so far is a whole completion that passed every check.

        It is when it ends with a cell line, and its cells, each sound, use every reuse surface.
        """
        return bool(self.cells) and self.end_allowed and ends_with_cell(self.sample.text)

    def accept(self, sample: Sample, cells: tuple[Cell, ...]) -> None:
        self.earlier.append((self.sample, self.cells))
        self.sample, self.cells, self.misses = sample, cells, 0
        if len(cells) > self.most_cells:
            self.most_cells, self.backs = len(cells), 0

    def reject(self, sample: Sample, problem: str, redraws: int, done: bool) -> None:
        """Count a rejected step; give up past ``redraws`` (or when ``done``); when stuck, end or go back.

        Each time it is stuck again before it has placed more cells than ever, it goes back one
        cell further.
        """
        self.redraws += 1
        self.misses += 1
        if self.redraws > redraws or done:
            why = (
                ""
                if self.redraws > redraws
                else " (it drew no more: another candidate had ended, or decoding is greedy)"
            )
            self.stop(f"{self.redraws} cells rejected, the last because {problem}{why}", sample)
        elif self.misses >= STUCK and self.cells and self.end_allowed:
            self.end_now = True
        elif self.misses >= STUCK and self.earlier:
            self.backs += 1
            for _ in range(min(self.backs, len(self.earlier))):
                self.sample, self.cells = self.earlier.pop()
            self.misses = 0

    def stop(self, why: str, sample: Sample | None = None) -> None:
        """Stop growing: at its last sound cell when its cells may end there, else as ``sample`` shows.

        Without ``sample`` it stays as it stands.
        """
        if self.may_stop_here:
            self.gave_up, self.cut_short = f"{why}; it ends after its last sound cell", True
        else:
            self.gave_up = why
            if sample is not None:
                self.sample = sample


@dataclass(frozen=True)
class StepProblem:
    """Why a step was rejected: its reason, and whether the checks could not judge its cell."""

    reason: str
    unjudged: bool = False


def _step_problem(
    text: str, context: Script, closed: Collection[Halfspace] = frozenset(), part: Sequence[Cell] | None = None
) -> tuple[StepProblem | None, Script | None]:
    """Why the last cell of ``text`` (a completion of ``context`` ending with a cell line) is unsound, or None.

    The cell follows ``part``'s cells (None: the context's) and the completion's cells before it.

    It is unsound too when it takes a ``closed`` half-space without standing beyond another
    closed face (:func:`~csgpt.script.reuse.off_side`; the guard forbids most as it is written),
    or when it lies in all of them at once: under the faces it is to be built on
    (:func:`~csgpt.complete.verdict.under_faces`).

    A cell the checks fail on (a :class:`~csgpt.errors.GeometryError` of the CAD kernel) is a
    problem of that cell, not of the run.
    """
    try:
        script = read_completion(text, context)
    except ScriptError as e:
        return StepProblem(f"it does not parse: {e.reason}"), None
    again = _defined_again(script, context)
    if again:
        return StepProblem(f"it defines {again}"), script
    *before, cell = (context.cells if part is None else tuple(part)) + script.cells
    beside = off_side([cell], closed)
    if beside:
        return StepProblem(f"it is built beside the faces: {side_problem(beside, context, len(before))}"), script
    try:
        fault = cell_fault(cell, before)
    except CsgptError as e:
        return StepProblem(f"its cell cannot be checked: {e}", unjudged=True), script
    if fault:
        return StepProblem(str(fault)), script
    under = under_faces([cell], closed)
    if under:
        return StepProblem(f"it is built under the faces: {under_problem(under, closed, context, len(before))}"), script
    return None, script


def _defined_again(script: Script, context: Script) -> str | None:
    """A new surface of ``script`` that repeats one already in scope (``"S10 as S9 again"``), or None.

    Such a twin passes every check, but a designer's part names each face once, and a cell
    between a surface and its twin is empty; the model is made to write the name it has.
    Twins within the input itself are the user's and are left alone.
    """
    first: dict[Surface, str] = {}
    for name, surface in script.names.items():
        if surface in first and name not in context.names:
            return f"{name} as {first[surface]} again"
        first.setdefault(surface, name)
    return None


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
    deadline: Deadline | None = None,
    progress: ProgressCallback | None = None,
    unbeaten: Callable[[tuple[Cell, ...]], bool] | None = None,
    enough: Callable[[tuple[Cell, ...]], bool] | None = None,
    closed: Collection[Halfspace] = frozenset(),
    part: Sequence[Cell] | None = None,
) -> list[Grown]:
    """Grow ``num`` candidates (one, greedy, at temperature 0) cell by cell, until each ends or stops, or time is up.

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
        deadline: when time is up; then every candidate still growing stops (at its last sound
            cell when its cells may end there, see :meth:`Grown.stop`).
        progress: called at each round and about twice a second while decoding.
        unbeaten: whether an ended candidate with these cells could be beaten only by a likelier
            one (None: every ended candidate; the most likely that passes is the answer). Once one
            such has ended, the candidates already less likely stop: none of them could be chosen.
        enough: which ended candidates the search settles for, as if unbeaten, once it has run
            :data:`PATIENCE` times as long as the first candidate took to end and none unbeaten
            has ended (None: every ended one): a wish of the choice's (a candidate that stays
            on the face) is not worth the whole time limit, while a text's is kept to.
        closed: the input's side of the faces the completion is built on (see
            :func:`csgpt.script.reuse.input_sides`), which a cell takes only as a bound beyond
            another of them (:func:`csgpt.script.reuse.off_side`).
        part: the input's cells each cell is checked against, when the prompt showed only some
            of them or a box around them (see :func:`csgpt.complete.complete`); None: ``context``'s.
    """
    say = progress or (lambda _: None)
    tokens = CellTokens(loaded.tokenizer)
    base = context.cells if part is None else tuple(part)
    rows = [Grown(Sample((), (), (), 0.0, False)) for _ in range(1 if temperature == 0 else num)]
    round = 0
    unbeatable: dict[int, tuple[bool, bool]] = {}  # by id(row), once it has ended: (unbeaten, enough)
    start, first_end = time.perf_counter(), None  # first_end: seconds into the search the first row ended
    settled = temperature == 0

    def report(stage: str) -> None:
        say(
            Progress(
                stage,
                candidates=len(rows),
                growing=sum(r.growing for r in rows),
                ended=sum(r.sample.finished for r in rows),
                cells=sum(len(r.cells) for r in rows),
                seconds_left=deadline.left if deadline is not None else None,
                time_limit=deadline.seconds if deadline is not None else None,
            )
        )

    while any(r.growing for r in rows) and not (deadline is not None and deadline.expired):
        for r in rows:
            r.end_allowed = not unused_surfaces(r.cells, reuse)
        _stop_without_room(rows, max_new_tokens)
        growing = [r for r in rows if r.growing]
        if not growing:
            break
        report(f"round {round + 1}")
        guard = ReferenceGuard(
            tokens, context, [r.sample.text for r in growing], [base + r.cells for r in growing], closed
        )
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
            max_step_tokens=STEP_TOKENS,
            deadline=deadline,
            tick=partial(report, f"round {round + 1}"),
        )
        round += 1
        # Once one candidate has ended (and so passed) that only a likelier one could beat, a rejected
        # one gives up instead of drawing again.
        for row, sample in zip(growing, samples):
            if sample.late:
                continue  # time is up: it stays as it stood before this round
            if sample.finished:
                row.sample = sample
            elif sample.dead:
                row.reject(sample, "its cell could no longer become sound", redraws, settled)
            elif sample.long:
                row.reject(sample, f"it wrote {STEP_TOKENS} tokens without a cell line", redraws, settled)
            elif not ends_with_cell(sample.text) or len(sample.ids) == len(row.sample.ids):
                row.stop("it did not end within the token limit", sample)
            else:
                problem, script = _step_problem(sample.text, context, closed, base)
                if problem is None and script is not None:
                    row.accept(sample, script.cells)
                else:
                    if problem is not None and problem.unjudged:
                        row.unjudged += 1
                    row.reject(sample, problem.reason if problem else "it does not parse", redraws, settled)
        for r in rows:
            if r.sample.finished and id(r) not in unbeatable:
                unbeatable[id(r)] = (unbeaten is None or unbeaten(r.cells), enough is None or enough(r.cells))
                first_end = time.perf_counter() - start if first_end is None else first_end
        waited = first_end is not None and time.perf_counter() - start >= PATIENCE * first_end
        winners = [
            r.sample.log_prob for r in rows if (v := unbeatable.get(id(r))) is not None and (v[0] or (waited and v[1]))
        ]
        if winners:
            settled = True
            _stop_outranked(rows, max(winners))
    for row in rows:
        if row.growing:
            row.end_allowed = not unused_surfaces(row.cells, reuse)
            row.stop(f"the time limit of {deadline.seconds:g} s was reached" if deadline else "it was stopped")
    return rows


def _stop_outranked(rows: Sequence[Grown], ended: float) -> None:
    """Stop the candidates less likely already than ``ended``, the log-probability of one that has ended.

    A candidate's log-probability only falls as it grows, and once one has ended the others no
    longer go back to a likelier earlier cell (a rejected step makes them give up), so what they
    hold now bounds what they could end with: none of them could be chosen.
    """
    for r in rows:
        if r.growing and r.sample.log_prob < ended:
            r.stop("it was less likely than a candidate that had ended, so it could not be chosen")


def _stop_without_room(rows: Sequence[Grown], max_new_tokens: int) -> None:
    """Stop the candidates that have no room left for another step within ``max_new_tokens``.

    The room a step needs is taken from the shortest step any candidate has made.
    """
    steps = [n for r in rows for n in r.step_tokens]
    if not steps:
        return
    shortest = min(steps)
    for r in rows:
        if r.growing and not r.end_now and max_new_tokens - len(r.sample.ids) < shortest:
            if r.cells and r.end_allowed:
                r.end_now = True  # the end marker needs one token
            else:
                r.stop(f"no room was left for another cell within {max_new_tokens} tokens")
