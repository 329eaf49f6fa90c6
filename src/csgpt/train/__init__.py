"""Training: pairs to prompts and token ids, a tokenizer, presets, and the training run.

:mod:`csgpt.train.prompts` is the contract with completion (how a pair becomes a prompt and a
target); :func:`train` runs a preset on a dataset folder and writes a self-contained model
folder. Importing this package is cheap; torch, transformers and peft load when a run starts.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from csgpt.train.model_card import MODEL_CARD, read_model_card
from csgpt.train.presets import PRESETS, TrainConfig, preset
from csgpt.train.prompts import PROMPT_FORMAT, Example, encode_example, encode_prompt, prompt_text, target_text

if TYPE_CHECKING:
    from csgpt.train.loop import TrainResult

__all__ = [
    "MODEL_CARD",
    "PRESETS",
    "PROMPT_FORMAT",
    "Example",
    "TrainConfig",
    "TrainResult",
    "encode_example",
    "encode_prompt",
    "preset",
    "prompt_text",
    "read_model_card",
    "target_text",
    "train",
]


def train(*args: Any, **kwargs: Any) -> TrainResult:
    """:func:`csgpt.train.loop.train` (imported on first use)."""
    from csgpt.train.loop import train as run

    return run(*args, **kwargs)


def __getattr__(name: str) -> Any:
    if name == "TrainResult":
        from csgpt.train.loop import TrainResult

        return TrainResult
    raise AttributeError(name)
