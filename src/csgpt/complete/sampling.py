"""Sampling completions from a model in one batch, under the grammar or without it.

A batch row may continue a prefix of an earlier sample (the completion so far, as token ids):
its grammar matcher is first advanced over the prefix, so the row goes on exactly where the
prefix stopped. Every token's log-probability is taken from the model's raw logits (before
temperature and grammar mask), so candidates compare by how likely the model itself finds them,
whatever the decoding settings.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from csgpt.complete.model import LoadedModel
from csgpt.errors import CsgptError

__all__ = ["Sample", "sample_completions"]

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
    """

    ids: tuple[int, ...]
    pieces: tuple[str, ...]
    log_probs: tuple[float, ...]
    end_log_prob: float
    finished: bool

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

    def cut(self, chars: int) -> Sample | None:
        """The unfinished sample of its first ``chars`` characters, or None when no token ends there."""
        total = 0
        for n, piece in enumerate(self.pieces):
            if total == chars:
                return Sample(self.ids[:n], self.pieces[:n], self.log_probs[:n], 0.0, False)
            total += len(piece)
        return Sample(self.ids, self.pieces, self.log_probs, 0.0, False) if total == chars else None


class _Grammar:
    """A logits processor that masks each row with its own grammar matcher (advanced over its prefix)."""

    def __init__(self, matchers: list[Any], vocab_size: int) -> None:
        import xgrammar

        self.matchers = matchers
        self.bitmask = xgrammar.allocate_token_bitmask(len(matchers), vocab_size)
        self.started = False

    def __call__(self, input_ids: Any, scores: Any) -> Any:
        import xgrammar

        if self.started:
            for i, matcher in enumerate(self.matchers):
                if not matcher.is_terminated():
                    matcher.accept_token(int(input_ids[i, -1]))
        self.started = True
        for i, matcher in enumerate(self.matchers):
            if not matcher.is_terminated():  # a finished row keeps its last mask, which allows the end marker
                matcher.fill_next_token_bitmask(self.bitmask, i)
        xgrammar.apply_token_bitmask_inplace(scores, self.bitmask.to(scores.device))
        return scores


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
            ``max_new_tokens``).

    Raises:
        CsgptError: the prompt leaves no room in the model's context, or bad settings.
    """
    import torch

    if num < 1 or max_new_tokens < 1 or temperature < 0:
        raise CsgptError("sampling needs at least one candidate, one new token and a temperature >= 0")
    greedy = temperature == 0
    rows = list(prefixes) if prefixes else [Sample((), (), (), 0.0, False)] * (1 if greedy else num)
    longest = max(len(r.ids) for r in rows)
    room = min(max_new_tokens - longest, loaded.context_length - len(prompt_ids) - longest)
    if room < 1:
        if prefixes:
            return list(prefixes)  # nothing left to write: the prefixes stay unfinished
        raise CsgptError(
            f"the prompt is {len(prompt_ids)} tokens and the model reads at most {loaded.context_length}: "
            "the input part is too large for this model"
        )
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
    if grammar is not None:
        vocab = loaded.model.config.vocab_size
        settings["logits_processor"] = [_Grammar(_matchers(grammar, rows), vocab)]
    with _SAMPLING, torch.inference_mode():
        torch.manual_seed(seed)
        out = model.generate(ids, attention_mask=mask, **settings)
    new = out.sequences[:, ids.shape[1] :]
    logits = torch.stack(out.logits, dim=1).float()  # raw: before temperature and grammar
    log_probs = torch.log_softmax(logits, dim=-1).gather(-1, new[:, : logits.shape[1], None])[..., 0]
    samples = []
    for r, row, lp in zip(rows, new.tolist(), log_probs.tolist()):
        end = row.index(eos) if eos in row else None
        kept = row if end is None else row[:end]
        samples.append(
            Sample(
                r.ids + tuple(kept),
                r.pieces + _pieces(tokenizer, kept),
                r.log_probs + tuple(lp[: len(kept)]),
                lp[end] if end is not None else 0.0,
                end is not None,
            )
        )
    return samples
