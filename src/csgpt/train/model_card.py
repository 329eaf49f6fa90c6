"""``csgpt.json``: what a model folder is, how it was trained and how to prompt it.

A model folder holds the weights (``model.safetensors``), ``config.json``, the tokenizer files and
``csgpt.json``, written last, so a folder with it is complete::

    {"kind": "csgpt-model", "prompt_format": 1, "prompt": {"with_text": true, "end": "eos", ...},
     "config": {...every TrainConfig field...}, "data": {...hashes and counts...},
     "training": {"steps": ..., "tokens_seen": ..., "wall_seconds": ..., "eval_loss": ...}, "versions": {...}}
"""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path
from typing import Any

from csgpt.errors import CsgptError
from csgpt.train.prompts import PROMPT_FORMAT

__all__ = ["MODEL_CARD", "read_model_card", "write_model_card"]

MODEL_CARD = "csgpt.json"
KIND = "csgpt-model"


def _versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    found = {}
    for name in ("csgpt", "torch", "transformers", "tokenizers", "accelerate", "peft"):
        with contextlib.suppress(PackageNotFoundError):
            found[name] = version(name)
    return found


def write_model_card(folder: str | Path, card: dict[str, Any]) -> Path:
    """Write ``csgpt.json`` (atomically), adding the kind, the prompt format and the package versions."""
    path = Path(folder) / MODEL_CARD
    full = {"kind": KIND, "prompt_format": PROMPT_FORMAT, **card, "versions": _versions()}
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(full, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, path)
    return path


def read_model_card(folder: str | Path) -> dict[str, Any]:
    """The ``csgpt.json`` of a model folder.

    Raises:
        CsgptError: the folder has none (not a finished ``csgpt train`` output), or its prompt
            format is not the one this csgpt writes.
    """
    path = Path(folder) / MODEL_CARD
    if not path.exists():
        raise CsgptError(f"{folder}: no {MODEL_CARD}; train a model with `csgpt train DATA -o {folder}`")
    card: dict[str, Any] = json.loads(path.read_text())
    if card.get("kind") != KIND or card.get("prompt_format") != PROMPT_FORMAT:
        raise CsgptError(
            f"{path}: prompt format {card.get('prompt_format')!r}, but this csgpt prompts with format "
            f"{PROMPT_FORMAT}; retrain the model with this version"
        )
    return card
