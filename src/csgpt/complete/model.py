"""Loading a trained model folder for completion, and the default models that ship in the package.

A model folder is what ``csgpt train`` writes (weights, tokenizer, ``csgpt.json``). Loading checks
its prompt format (:func:`csgpt.train.model_card.read_model_card`) and keeps, beside model and
tokenizer, the grammar compiler for its vocabulary; compiled grammars are cached per input size,
since an input's grammar depends only on how many surfaces and cells it has.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from csgpt.complete.grammar import GrammarLimits, completion_grammar
from csgpt.errors import CsgptError
from csgpt.train.model_card import read_model_card

__all__ = ["DEFAULT_MODELS", "LoadedModel", "default_model_dir", "load_model"]

DEFAULT_MODELS = Path(__file__).resolve().parent.parent / "models"
"""Where the default models ship: ``text/`` (prompted with a text line) and ``no-text/``."""

_LOADED: dict[Path, LoadedModel] = {}
_LOCK = threading.Lock()


@dataclass
class LoadedModel:
    """A model ready to complete: weights, tokenizer, card and grammar compiler.

    Attributes:
        folder: the model folder.
        model: the ``transformers`` causal LM, in eval mode.
        tokenizer: its tokenizer (with bos and eos).
        card: the folder's ``csgpt.json``.
    """

    folder: Path
    model: Any
    tokenizer: Any
    card: dict[str, Any]
    compiler: Any = field(repr=False)
    _grammars: dict[tuple[int, int, GrammarLimits], Any] = field(default_factory=dict, repr=False)
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @property
    def with_text(self) -> bool:
        """Whether the model was trained with text lines in its prompts."""
        return bool(self.card.get("prompt", {}).get("with_text", False))

    @property
    def context_length(self) -> int:
        return int(self.card.get("prompt", {}).get("context_length", 1024))

    def grammar(self, input_surfaces: int, input_cells: int, limits: GrammarLimits) -> Any:
        """The compiled grammar of completions of an input with these counts (cached)."""
        key = (input_surfaces, input_cells, limits)
        with self._lock:
            if key not in self._grammars:
                if len(self._grammars) >= 256:
                    self._grammars.clear()
                self._grammars[key] = self.compiler.compile_grammar(
                    completion_grammar(input_surfaces, input_cells, limits)
                )
            return self._grammars[key]


def default_model_dir(with_text: bool) -> Path:
    """The shipped default model for prompts with or without a text."""
    return DEFAULT_MODELS / ("text" if with_text else "no-text")


def _load(folder: Path) -> LoadedModel:
    import torch
    import xgrammar
    from transformers import AutoModelForCausalLM, AutoTokenizer

    card = read_model_card(folder)
    try:
        tokenizer = AutoTokenizer.from_pretrained(folder)
        model = AutoModelForCausalLM.from_pretrained(folder, dtype=torch.float32)
    except (OSError, ValueError) as e:
        raise CsgptError(f"{folder}: cannot load the model ({e}); is it a complete `csgpt train` output?") from None
    if tokenizer.eos_token_id is None:
        raise CsgptError(f"{folder}: the tokenizer has no eos token, which ends every completion")
    model.eval()
    info = xgrammar.TokenizerInfo.from_huggingface(tokenizer, vocab_size=model.config.vocab_size)
    compiler = xgrammar.GrammarCompiler(info, cache_enabled=False)
    return LoadedModel(folder, model, tokenizer, card, compiler)


def load_model(folder: str | Path | None = None, *, with_text: bool = False) -> LoadedModel:
    """Load a model folder once per process (later calls return the same object).

    Args:
        folder: a ``csgpt train`` output; None for the default model that ships in the package.
        with_text: which default to load when ``folder`` is None.

    Raises:
        CsgptError: the folder is missing, incomplete, or of a prompt format this csgpt does not know.
    """
    path = Path(folder) if folder is not None else default_model_dir(with_text)
    if not path.is_dir():
        hint = "train one with `csgpt train`" if folder is not None else "this installation ships no default model"
        raise CsgptError(f"model folder {path} does not exist; {hint}, or name one with --model")
    path = path.resolve()
    with _LOCK:
        if path not in _LOADED:
            _LOADED[path] = _load(path)
        return _LOADED[path]
