"""A byte-level BPE tokenizer trained on the scripts themselves (for the models trained from scratch).

Pre-tokenization, in order:

1. every line break closes a piece (``)\\n`` stays together, the next line starts a new piece), so
   a prompt, which ends with a line break, always ends on a token boundary;
2. with ``pretokenizer="words"`` only: every word of plain text is a piece of its own (see below);
3. every digit is a piece of its own, so numbers are spelt digit by digit (the model learns
   arithmetic-like regularities of coordinates instead of memorising thousands of number tokens);
4. bytes are mapped to printable characters (byte-level: any text encodes, nothing is unknown).

With ``pretokenizer="lines"`` (the default) BPE may merge anything else inside a line, so
``" = openmc.XPlane(x"`` becomes one token; ``"bytelevel"`` instead applies GPT-2's word regex
within lines (words, numbers, punctuation and spaces apart): on MFCAD pairs it needs about 1.5
times as many tokens for the same scripts.

``"words"`` is ``"lines"`` with the words of a text kept apart: a run of letters (apostrophes and
inner hyphens too), with the space before it, is a piece when it ends where a word of prose ends
(before a space, a comma, ``;``, ``!``, ``?``, ``)``, a full stop that ends a sentence, or the line's
end). So no token spans two words or a whole ``# text:`` line, and a phrasing the describer never
wrote costs about as many tokens as one it did. A name in a script line is followed by ``.``,
``(`` or ``=`` (``openmc.XPlane(x0=``), or is a surface's letter before its digits, so script
lines split as with ``"lines"``: only ``import openmc`` is cut into its two words.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from csgpt.errors import CsgptError

__all__ = ["PRETOKENIZERS", "SPECIAL_TOKENS", "train_tokenizer"]

SPECIAL_TOKENS = {"bos_token": "<|bos|>", "eos_token": "<|eos|>", "pad_token": "<|pad|>"}
PRETOKENIZERS = ("lines", "bytelevel", "words")

WORD = r" ?[A-Za-z']+(?:-[A-Za-z']+)*(?=[ ,;!?)\n]|\.(?:[ \n]|$)|$)"
"""A word of prose, with the space before it: a piece of its own under ``pretokenizer="words"``."""


def _pre_tokenizer(kind: str) -> Any:
    from tokenizers import Regex
    from tokenizers import pre_tokenizers as pt

    if kind not in PRETOKENIZERS:
        raise CsgptError(f"pretokenizer must be one of {', '.join(PRETOKENIZERS)}, not {kind!r}")
    words = [pt.Split(Regex(WORD), behavior="isolated")] if kind == "words" else []
    return pt.Sequence(
        [
            pt.Split("\n", behavior="merged_with_previous"),
            *words,
            pt.Digits(individual_digits=True),
            pt.ByteLevel(add_prefix_space=False, use_regex=kind == "bytelevel"),
        ]
    )


def train_tokenizer(
    texts: Iterable[str], vocab_size: int, pretokenizer: str = "lines", model_max_length: int = 1024
) -> Any:
    """Train a byte-level BPE tokenizer on ``texts``.

    Args:
        texts: the training texts (prompts and targets of the train split).
        vocab_size: the most tokens, special tokens included; training stops earlier when no
            pair of pieces is left to merge, so the vocabulary can be smaller.
        pretokenizer: ``"lines"``, ``"bytelevel"`` or ``"words"`` (see the module's docstring).
        model_max_length: the context length the tokenizer reports.

    Returns:
        A ``transformers.PreTrainedTokenizerFast`` with bos, eos and pad tokens.

    Raises:
        CsgptError: an unknown pretokenizer, or a vocabulary too small for the byte alphabet.
    """
    from tokenizers import Tokenizer, decoders, models, pre_tokenizers, trainers
    from transformers import PreTrainedTokenizerFast

    alphabet = pre_tokenizers.ByteLevel.alphabet()
    if vocab_size < len(alphabet) + len(SPECIAL_TOKENS):
        raise CsgptError(
            f"vocab_size must be at least {len(alphabet) + len(SPECIAL_TOKENS)} (bytes and special tokens)"
        )
    tok = Tokenizer(models.BPE())
    tok.pre_tokenizer = _pre_tokenizer(pretokenizer)
    tok.decoder = decoders.ByteLevel()
    trainer = trainers.BpeTrainer(
        vocab_size=vocab_size,
        special_tokens=list(SPECIAL_TOKENS.values()),
        initial_alphabet=alphabet,
        show_progress=False,
    )
    tok.train_from_iterator(texts, trainer)
    return PreTrainedTokenizerFast(tokenizer_object=tok, model_max_length=model_max_length, **SPECIAL_TOKENS)
