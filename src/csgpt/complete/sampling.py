"""Sampling completions from a model in one batch, under the grammar or without it.

Every candidate's log-probability is taken from the model's raw logits (before temperature and
grammar mask), so candidates compare by how likely the model itself finds them, whatever the
decoding settings.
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
    """One sampled completion.

    Attributes:
        text: the completion, without the end marker.
        tokens: how many tokens it took (the end marker included when it ended).
        log_prob: the sum of the model's log-probabilities of those tokens.
        finished: whether it ended with the end marker within the token limit.
    """

    text: str
    tokens: int
    log_prob: float
    finished: bool


def sample_completions(
    loaded: LoadedModel,
    prompt_ids: Sequence[int],
    *,
    num: int,
    temperature: float,
    max_new_tokens: int,
    seed: int,
    grammar: Any | None,
) -> list[Sample]:
    """Sample ``num`` completions of one prompt.

    Args:
        loaded: the model.
        prompt_ids: the prompt's ids (:func:`csgpt.train.prompts.encode_prompt`).
        num: how many candidates; with ``temperature`` 0 there is one, the greedy one.
        temperature: the sampling temperature (0: greedy).
        max_new_tokens: the most tokens per candidate (fewer when the context has less room).
        seed: seed of the sampling.
        grammar: a compiled grammar (:meth:`LoadedModel.grammar`), or None for unconstrained text.

    Raises:
        CsgptError: the prompt leaves no room in the model's context, or bad settings.
    """
    import torch
    from xgrammar.contrib.hf import LogitsProcessor

    if num < 1 or max_new_tokens < 1 or temperature < 0:
        raise CsgptError("sampling needs at least one candidate, one new token and a temperature >= 0")
    room = loaded.context_length - len(prompt_ids)
    if room < 2:
        raise CsgptError(
            f"the prompt is {len(prompt_ids)} tokens and the model reads at most {loaded.context_length}: "
            "the input part is too large for this model"
        )
    greedy = temperature == 0
    tokenizer, model = loaded.tokenizer, loaded.model
    eos = tokenizer.eos_token_id
    settings: dict[str, Any] = {
        "max_new_tokens": min(max_new_tokens, room),
        "do_sample": not greedy,
        "num_return_sequences": 1 if greedy else num,
        "pad_token_id": tokenizer.pad_token_id if tokenizer.pad_token_id is not None else eos,
        "eos_token_id": eos,
        "return_dict_in_generate": True,
        "output_logits": True,
    }
    if not greedy:
        settings.update(temperature=temperature, top_k=0, top_p=1.0)
    if grammar is not None:
        settings["logits_processor"] = [LogitsProcessor(grammar)]  # a fresh one per call: it keeps state
    ids = torch.tensor([list(prompt_ids)], dtype=torch.long)
    with _SAMPLING, torch.inference_mode():
        torch.manual_seed(seed)
        out = model.generate(ids, attention_mask=torch.ones_like(ids), **settings)
    new = out.sequences[:, ids.shape[1] :]
    logits = torch.stack(out.logits, dim=1).float()  # raw: before temperature and grammar
    log_probs = torch.log_softmax(logits, dim=-1).gather(-1, new[:, : logits.shape[1], None])[..., 0]
    samples = []
    for row, lp in zip(new.tolist(), log_probs):
        end = row.index(eos) if eos in row else None
        count = len(row) if end is None else end + 1
        text = tokenizer.decode(row[: count if end is None else end], skip_special_tokens=False)
        samples.append(Sample(text, count, float(lp[:count].sum()), end is not None))
    return samples
