"""How a training pair becomes text and token ids: the one definition training and completion share.

The prompt is the input script with its header set to the pair's text: the ``# reuse:`` line
first, then ``# text: ...`` when there is a text, then the rest of the script unchanged. The
target is the output script, which ends with a newline. In token ids::

    [bos] prompt ids | target ids [eos]

with the prompt and the target encoded separately, so a prompt encodes to the same ids at
training and at completion whatever the target. The end marker is the tokenizer's eos token;
a completion is the text generated before it. The loss is on the target and the eos only
(labels -100 on bos and prompt).

:data:`PROMPT_FORMAT` names this contract; a model records it in ``csgpt.json`` and the
completion command refuses a model whose format it does not know.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from csgpt.errors import CsgptError
from csgpt.examples import EXAMPLES
from csgpt.script.header import REUSE_PREFIX, TEXT_PREFIX
from csgpt.script.writer import write_pair

__all__ = [
    "IGNORE_INDEX",
    "PROMPT_FORMAT",
    "Example",
    "encode_example",
    "encode_examples",
    "encode_prompt",
    "format_fingerprint",
    "prompt_text",
    "target_text",
]

PROMPT_FORMAT = 1
IGNORE_INDEX = -100


@dataclass(frozen=True)
class Example:
    """One encoded pair: the ids of ``[bos] prompt target [eos]`` and their labels.

    Attributes:
        input_ids: the token ids.
        labels: the ids the loss is taken on, :data:`IGNORE_INDEX` on bos and prompt.
        prompt_length: how many leading ids are bos and prompt.
    """

    input_ids: tuple[int, ...]
    labels: tuple[int, ...]
    prompt_length: int

    def __len__(self) -> int:
        return len(self.input_ids)


def prompt_text(input_script: str, text: str | None = None) -> str:
    """The prompt for an input script: its text line set to ``text``, or removed when ``text`` is empty.

    Args:
        input_script: an input script (``# reuse: ...``, optional ``# text: ...``, ``import openmc``, ...).
        text: the description of the wanted output, on one line; None or blank for none.

    Raises:
        CsgptError: the text has a line break.
    """
    lines = input_script.splitlines()
    header = 0
    while header < len(lines) and lines[header].startswith("#"):
        header += 1
    kept = [line for line in lines[:header] if not line.startswith(TEXT_PREFIX)]
    text = (text or "").strip()
    if "\n" in text or "\r" in text:
        raise CsgptError(f"a prompt's text must be one line, got {text!r}")
    if text:
        at = 1 if kept and kept[0].startswith(REUSE_PREFIX) else 0
        kept.insert(at, f"{TEXT_PREFIX} {text}")
    return "\n".join([*kept, *lines[header:]]) + "\n"


def target_text(output_script: str) -> str:
    """The target for an output script: the script, ending with exactly one newline."""
    return output_script.rstrip("\n") + "\n"


def _ids(tokenizer: Any, texts: Sequence[str]) -> list[list[int]]:
    if not texts:
        return []
    ids: list[list[int]] = tokenizer(list(texts), add_special_tokens=False, verbose=False)["input_ids"]
    return ids


def _bos(tokenizer: Any) -> list[int]:
    return [] if tokenizer.bos_token_id is None else [tokenizer.bos_token_id]


def encode_prompt(tokenizer: Any, input_script: str, text: str | None = None) -> list[int]:
    """The ids a model is prompted with: bos and the prompt, exactly as in training."""
    return _bos(tokenizer) + _ids(tokenizer, [prompt_text(input_script, text)])[0]


def encode_examples(
    tokenizer: Any, rows: Sequence[Mapping[str, Any]], with_text: bool, max_length: int
) -> list[Example | None]:
    """:func:`encode_example` for many rows at once (the tokenizer encodes them in one batch)."""
    if tokenizer.eos_token_id is None:
        raise CsgptError("the tokenizer has no eos token, which ends every target; give it one")
    prompts = [prompt_text(r["input"], r.get("text") if with_text else None) for r in rows]
    targets = [target_text(r["output"]) for r in rows]
    bos, eos = _bos(tokenizer), [tokenizer.eos_token_id]
    out: list[Example | None] = []
    for p, t in zip(_ids(tokenizer, prompts), _ids(tokenizer, targets)):
        n = len(bos) + len(p)
        if n + len(t) + 1 > max_length:
            out.append(None)
            continue
        out.append(Example(tuple(bos + p + t + eos), (IGNORE_INDEX,) * n + tuple(t + eos), n))
    return out


def encode_example(tokenizer: Any, row: Mapping[str, Any], with_text: bool, max_length: int) -> Example | None:
    """A dataset row (``input``, ``output``, ``text``) as token ids with labels on the target only.

    Args:
        tokenizer: a Hugging Face tokenizer with an eos token.
        row: a row of the dataset's shards, or any mapping with ``input`` and ``output``.
        with_text: whether the prompt carries the row's text (rows with an empty text get none).
        max_length: the most ids an example may have.

    Returns:
        The example, or None when it has more than ``max_length`` ids (a cut target would teach
        the model to stop nowhere, so long pairs are left out rather than truncated).

    Raises:
        CsgptError: the tokenizer has no eos token, or the text has a line break.
    """
    return encode_examples(tokenizer, [row], with_text, max_length)[0]


def format_fingerprint() -> str:
    """A short hash of how a fixed example pair is written and prompted today.

    A model records it in ``csgpt.json``; when the script writer or the prompt changes, the hash
    changes and a test fails until the shipped models are retrained.
    """
    import hashlib

    cells = EXAMPLES["manifold"]().cells
    text = "a boss on top"
    source, output = write_pair(cells[:2], cells[2:], text)
    sample = prompt_text(source, text) + "\x00" + prompt_text(source) + "\x00" + target_text(output)
    return f"{PROMPT_FORMAT}-" + hashlib.sha256(sample.encode()).hexdigest()[:16]
