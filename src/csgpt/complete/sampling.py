"""Sampling completions from a model in one batch, under the grammar or without it.

A batch row may continue a prefix of an earlier sample (the completion so far, as token ids):
its grammar matcher is first advanced over the prefix, so the row goes on exactly where the
prefix stopped. A row may be stopped after the next cell line it writes (to check that cell
before going on, and after at most so many tokens of it), and kept from ending (while its cells
leave a reuse surface unused). A deadline is looked at after every decoding step: once it has
passed, every row stops where it stands and comes back marked late.
Every token's log-probability is taken from the logits before temperature, but after the grammar's
and the guard's masks (they write into the scores in place, and ``generate`` keeps those): the
model's probability renormalised over what it was allowed to write, so a token the grammar forces
has log-probability 0. Candidates compare by that, whatever the temperature; a caller that needs
the model's own probability of a forced token (the end after an edit's remove line) runs the
model on it itself.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Literal, get_args

from csgpt.complete.budget import Deadline
from csgpt.complete.model import LoadedModel
from csgpt.errors import CsgptError
from csgpt.script.lines import is_cell_line

__all__ = ["FREE", "NOT_YET", "NOW", "CellGuard", "Ending", "Sample", "decoding_threads", "sample_completions"]

TICK_SECONDS = 0.5
"""How often, at most, the decoding calls its ``tick`` (progress, and the chance to cancel)."""

# generate() draws from torch's global generator: one sampling at a time keeps --seed meaningful.
_SAMPLING = threading.Lock()


@dataclass(frozen=True)
class Sample:
    """One sampled completion (prefix included).

    Attributes:
        ids: its token ids, without the end marker.
        pieces: the text of each token (they join to ``text``).
        log_probs: the model's log-probability of each token of ``ids``.
        end_log_prob: that of the end marker, when it ended.
        finished: whether it ended with the end marker within the token limit.
        dead: whether a guard stopped it in a cell that could no longer become sound.
        late: whether the deadline stopped it before it ended or finished its step.
        long: whether its step ran past the most tokens a step may have, without a cell line.
    """

    ids: tuple[int, ...]
    pieces: tuple[str, ...]
    log_probs: tuple[float, ...]
    end_log_prob: float
    finished: bool
    dead: bool = False
    late: bool = False
    long: bool = False

    @property
    def text(self) -> str:
        return "".join(self.pieces)

    @property
    def tokens(self) -> int:
        """Its length in tokens, the end marker included when it ended."""
        return len(self.ids) + self.finished

    @property
    def log_prob(self) -> float:
        """The log-probability of the whole completion (and of its end, when it ended)."""
        return sum(self.log_probs) + (self.end_log_prob if self.finished else 0.0)


Ending = Literal["free", "not yet", "now"]
"""When a row may end: as the model likes; not while it may write anything else; at once."""

FREE: Ending = "free"
NOT_YET: Ending = "not yet"
NOW: Ending = "now"

CellGuard = Callable[[int, str], Sequence[int]]
"""Asked before each token of a cell line: ``guard(row, step)``, with ``step`` the row's text
since its prefix. It answers the tokens the row may not write next. A row left with no token it
may write is dead (its cell can no longer become sound): it is stopped and comes back marked
:attr:`Sample.dead`."""


class _Lines:
    """Follows a row's text token by token and tells when a cell line has just ended.

    The script format puts one statement on a line and a cell line starts with ``C``; the
    pre-tokenizer splits the text after each newline, so a token never runs on past one. A row
    starts at a line start: every prefix is empty or ends with a cell line.
    """

    def __init__(self) -> None:
        self.at_start, self.in_cell = True, False

    def cell_ended(self, piece: str) -> bool:
        if self.at_start and piece:
            self.in_cell, self.at_start = is_cell_line(piece), False
        if "\n" not in piece:
            return False
        self.at_start = True
        return self.in_cell


class _Steps:
    """A stopping criterion that follows each row's text and stops the row after its first cell line.

    With a guard it also stops a row the guard found dead; with ``max_tokens``, a row whose step
    has that many tokens and no cell line yet (it is marked long); and a row that has written
    its own ``room`` (what its prefix leaves of the token limit).
    """

    def __init__(self, tokenizer: Any, rows: int, max_tokens: int | None = None, room: Sequence[int] = ()) -> None:
        self.tokenizer, self.max_tokens = tokenizer, max_tokens
        self.room = list(room)
        self.lines = [_Lines() for _ in range(rows)]
        self.text = [""] * rows
        self.length = [0] * rows  # tokens written up to the stop
        self.stopped = [False] * rows
        self.dead = [False] * rows
        self.long = [False] * rows

    def __call__(self, input_ids: Any, scores: Any, **kwargs: Any) -> Any:
        import torch

        for i, lines in enumerate(self.lines):
            if not self.stopped[i]:
                piece = self.tokenizer.decode([int(input_ids[i, -1])], skip_special_tokens=False)
                self.text[i] += piece
                self.length[i] += 1
                ended = lines.cell_ended(piece)
                self.long[i] = not ended and self.max_tokens is not None and self.length[i] >= self.max_tokens
                full = bool(self.room) and self.length[i] >= self.room[i]
                self.stopped[i] = ended or self.dead[i] or self.long[i] or full
        return torch.tensor(self.stopped, dtype=torch.bool, device=input_ids.device)

    def in_cell(self, row: int) -> bool:
        return not self.stopped[row] and self.lines[row].in_cell and not self.lines[row].at_start


class _Clock:
    """A stopping criterion that stops every row once the deadline has passed, and ticks now and then."""

    def __init__(self, deadline: Deadline | None, tick: Callable[[], None] | None) -> None:
        self.deadline, self.tick = deadline, tick
        self.fired = False
        self.last_tick = time.monotonic()

    def __call__(self, input_ids: Any, scores: Any, **kwargs: Any) -> Any:
        import torch

        if self.tick is not None and time.monotonic() - self.last_tick >= TICK_SECONDS:
            self.last_tick = time.monotonic()
            self.tick()
        self.fired = self.fired or (self.deadline is not None and self.deadline.expired)
        return torch.full((input_ids.shape[0],), self.fired, dtype=torch.bool, device=input_ids.device)


@contextmanager
def decoding_threads(threads: int) -> Iterator[None]:
    """Let torch use ``threads`` CPU threads inside the block (0: leave torch's setting), then restore it.

    Torch's default is one thread per core; where other work shares the cores those threads wait
    on one another at every small matrix product, and a small model decodes many times slower.
    """
    import torch

    if threads < 1:
        yield
        return
    before = torch.get_num_threads()
    torch.set_num_threads(threads)
    try:
        yield
    finally:
        torch.set_num_threads(before)


class _Masks:
    """A logits processor: each row's grammar matcher (advanced over its prefix), and two rules.

    Each row ends as its entry of ``endings`` says (:data:`FREE`, :data:`NOT_YET`, :data:`NOW`). In a cell line, the
    guard (if any) forbids tokens or finds the row dead; rows that ``steps`` stopped are left alone.
    """

    def __init__(
        self,
        matchers: list[Any] | None,
        vocab_size: int,
        eos: int,
        endings: Sequence[Ending],
        steps: _Steps | None,
        guard: CellGuard | None,
        deadline: Deadline | None = None,
    ) -> None:
        import xgrammar

        self.matchers = matchers
        self.bitmask = xgrammar.allocate_token_bitmask(len(endings), vocab_size) if matchers else None
        self.eos, self.endings, self.steps, self.guard = eos, list(endings), steps, guard
        self.deadline = deadline
        self.started = False

    def __call__(self, input_ids: Any, scores: Any) -> Any:
        import xgrammar

        live = [not (self.steps and self.steps.stopped[i]) for i in range(len(self.endings))]
        if self.matchers is not None and self.bitmask is not None:
            for i, matcher in enumerate(self.matchers):
                if self.started and live[i] and not matcher.is_terminated():
                    matcher.accept_token(int(input_ids[i, -1]))
            for i, matcher in enumerate(self.matchers):
                if live[i] and not matcher.is_terminated():  # a finished row keeps its last mask, which allows the end
                    matcher.fill_next_token_bitmask(self.bitmask, i)
            xgrammar.apply_token_bitmask_inplace(scores, self.bitmask.to(scores.device))
        self.started = True
        for i, ending in enumerate(self.endings):
            if live[i] and ending == NOT_YET:
                _forbid(scores, i, [self.eos])
            elif live[i] and ending == NOW and bool(scores[i, self.eos] > float("-inf")):
                end = scores[i, self.eos].clone()
                scores[i] = float("-inf")
                scores[i, self.eos] = end
            if live[i]:
                self._guard_cell(i, scores)
        return scores

    def _guard_cell(self, row: int, scores: Any) -> None:
        steps = self.steps
        if self.guard is None or steps is None or not steps.in_cell(row):
            return
        if self.deadline is not None and self.deadline.expired:  # every row stops after this token
            return
        forbid = list(self.guard(row, steps.text[row]))
        if forbid:
            allowed = scores[row] > float("-inf")
            steps.dead[row] = int(allowed.sum()) == int(allowed[forbid].sum())
            if not steps.dead[row]:  # a dead row is stopped after this token, whichever it is
                scores[row, forbid] = float("-inf")


def _forbid(scores: Any, row: int, tokens: list[int]) -> None:
    """Mask ``tokens`` in ``row`` unless nothing else is allowed there."""
    allowed = scores[row] > float("-inf")
    if int(allowed.sum()) > int(allowed[tokens].sum()):
        scores[row, tokens] = float("-inf")


def _matchers(grammar: Any, prefixes: Sequence[Sample]) -> list[Any]:
    import xgrammar

    matchers = []
    for prefix in prefixes:
        matcher = xgrammar.GrammarMatcher(grammar)
        for token in prefix.ids:
            if not matcher.accept_token(token):
                raise CsgptError("a prefix to continue is not in the grammar")
        matchers.append(matcher)
    return matchers


def _pieces(tokenizer: Any, ids: list[int]) -> tuple[str, ...]:
    pieces = tuple(tokenizer.decode([t], skip_special_tokens=False) for t in ids)
    whole = tokenizer.decode(ids, skip_special_tokens=False)
    if "".join(pieces) != whole:  # a character split over tokens: keep the text, lose the cut points
        return (whole,) + ("",) * (len(ids) - 1) if ids else ()
    return pieces


MIN_CELL_TOKENS = 64
"""Fewest tokens of the model's context a prompt must leave: about what one cell and its surfaces take."""


def sample_completions(
    loaded: LoadedModel,
    prompt_ids: Sequence[int],
    *,
    num: int,
    temperature: float,
    max_new_tokens: int,
    seed: int,
    grammar: Any | None,
    prefixes: Sequence[Sample] | None = None,
    stop_after_cell: bool = False,
    endings: Sequence[Ending] | None = None,
    guard: CellGuard | None = None,
    max_step_tokens: int | None = None,
    deadline: Deadline | None = None,
    tick: Callable[[], None] | None = None,
) -> list[Sample]:
    """Sample completions of one prompt, from scratch or continuing prefixes.

    Args:
        loaded: the model.
        prompt_ids: the prompt's ids (:func:`csgpt.train.prompts.encode_prompt`).
        num: how many candidates, when there are no prefixes; with ``temperature`` 0 there is
            one, the greedy one.
        temperature: the sampling temperature (0: greedy).
        max_new_tokens: the most tokens of a completion, its prefix included.
        seed: seed of the sampling.
        grammar: a compiled grammar (:meth:`LoadedModel.grammar`), or None for unconstrained text.
        prefixes: unfinished samples to continue, one row each (their own tokens count against
            ``max_new_tokens``); each is empty or ends with a cell line.
        stop_after_cell: stop each row after the next cell line it writes (it comes back
            unfinished, ending with that line) or when it ends.
        endings: per row, when it may end: :data:`FREE` (as the model likes, the default),
            :data:`NOT_YET` (the end marker is masked while the row may write anything else) or
            :data:`NOW` (only the end marker is allowed, where the grammar allows it).
        guard: with ``stop_after_cell``, asked before each token of a cell line (see
            :data:`CellGuard`); a dead row comes back cut where it stopped.
        max_step_tokens: with ``stop_after_cell``, stop a row after this many tokens without a
            cell line (it comes back marked :attr:`Sample.long`).
        deadline: once it has passed, every row stops after its current token (and comes back
            marked :attr:`Sample.late` unless it had ended or stopped before).
        tick: called about every :data:`TICK_SECONDS` while decoding (to report progress; an
            exception it raises, such as a cancellation, ends the sampling).

    Raises:
        CsgptError: the prompt leaves no room in the model's context, or bad settings.
    """
    import torch

    if num < 1 or max_new_tokens < 1 or temperature < 0:
        raise CsgptError("sampling needs at least one candidate, one new token and a temperature >= 0")
    greedy = temperature == 0
    rows = list(prefixes) if prefixes else [Sample((), (), (), 0.0, False)] * (1 if greedy else num)
    longest = max(len(r.ids) for r in rows)
    # Each row may write what its own prefix leaves of max_new_tokens (the steps stop it there);
    # the batch, left-padded to the longest prefix, must fit the model's context.
    room = min(max_new_tokens - min(len(r.ids) for r in rows), loaded.context_length - len(prompt_ids) - longest)
    if longest == 0 and loaded.context_length - len(prompt_ids) < MIN_CELL_TOKENS:
        left = max(loaded.context_length - len(prompt_ids), 0)
        raise CsgptError(
            f"the prompt is {len(prompt_ids)} tokens and the model reads at most {loaded.context_length}: that "
            f"leaves {left} tokens, fewer than a cell takes (about {MIN_CELL_TOKENS}); the input part is too "
            "large for this model: give it fewer cells (those around the surfaces to build on; "
            "`csgpt complete --cells N` keeps N of them)"
        )
    if room < 1:
        return list(prefixes or ())  # nothing left to write: the prefixes stay unfinished
    tokenizer, model = loaded.tokenizer, loaded.model
    eos = tokenizer.eos_token_id
    pad = tokenizer.pad_token_id if tokenizer.pad_token_id is not None else eos
    ids = torch.full((len(rows), len(prompt_ids) + longest), pad, dtype=torch.long)
    mask = torch.zeros_like(ids)
    for i, r in enumerate(rows):  # left padding: every row's last token is the newest
        row = [*prompt_ids, *r.ids]
        ids[i, ids.shape[1] - len(row) :] = torch.tensor(row)
        mask[i, ids.shape[1] - len(row) :] = 1
    settings: dict[str, Any] = {
        "max_new_tokens": room,
        "do_sample": not greedy,
        "pad_token_id": pad,
        "eos_token_id": eos,
        "return_dict_in_generate": True,
        "output_logits": True,
    }
    if not greedy:
        settings.update(temperature=temperature, top_k=0, top_p=1.0)
    rooms = [max_new_tokens - len(r.ids) for r in rows]
    steps = _Steps(tokenizer, len(rows), max_step_tokens, rooms) if stop_after_cell else None
    clock = _Clock(deadline, tick)
    settings["stopping_criteria"] = [clock] if steps is None else [steps, clock]
    endings = list(endings) if endings is not None else [FREE] * len(rows)
    if len(endings) != len(rows) or not set(endings) <= set(get_args(Ending)):
        raise CsgptError(f"give one of {FREE!r}, {NOT_YET!r}, {NOW!r} per row as its ending")
    if grammar is not None or set(endings) != {FREE} or (guard is not None and steps is not None):
        matchers = _matchers(grammar, rows) if grammar is not None else None
        masks = _Masks(matchers, loaded.model.config.vocab_size, eos, endings, steps, guard, deadline)
        settings["logits_processor"] = [masks]
    with _SAMPLING, torch.inference_mode():
        torch.manual_seed(seed)
        out = model.generate(ids, attention_mask=mask, **settings)
    new = out.sequences[:, ids.shape[1] :]
    logits = torch.stack(out.logits, dim=1).float()  # before temperature; after the masks (in place)
    log_probs = torch.log_softmax(logits, dim=-1).gather(-1, new[:, : logits.shape[1], None])[..., 0]
    samples = []
    for i, (r, row, lp) in enumerate(zip(rows, new.tolist(), log_probs.tolist())):
        if steps is not None and steps.stopped[i]:  # what follows the stop is padding
            row = row[: steps.length[i]]
        end = row.index(eos) if eos in row else None
        kept = row if end is None else row[:end]
        stopped = steps is not None and steps.stopped[i]
        samples.append(
            Sample(
                r.ids + tuple(kept),
                r.pieces + _pieces(tokenizer, kept),
                r.log_probs + tuple(lp[: len(kept)]),
                lp[end] if end is not None else 0.0,
                end is not None,
                stopped and steps is not None and steps.dead[i],
                clock.fired and end is None and not stopped,
                stopped and steps is not None and steps.long[i],
            )
        )
    return samples
