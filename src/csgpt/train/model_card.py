"""``csgpt.json``: what a model folder is, how it was trained and how to prompt it.

A model folder holds the weights (``model.safetensors``), ``config.json``, the tokenizer files and
``csgpt.json``, written last, so a folder with it is complete::

    {"kind": "csgpt-model", "prompt_format": 1, "prompt": {"with_text": true, "end": "eos", ...},
     "config": {...every TrainConfig field...}, "data": {...hashes and counts, "sources": [...]},
     "training": {"steps": ..., "tokens_seen": ..., "wall_seconds": ..., "eval_loss": ...}, "versions": {...}}

``data.sources`` is the mix the model learnt from, taken from the dataset's ``dataset.json``: each
source's name, kind, weight and licence, its parts and sub-parts, its train pairs as written and
their share of the train split. A dataset built before sources were recorded gives none.
"""

from __future__ import annotations

import contextlib
import json
import os
from pathlib import Path
from typing import Any

from csgpt.errors import CsgptError
from csgpt.train.prompts import PROMPT_FORMAT

__all__ = ["MODEL_CARD", "data_sources", "read_model_card", "write_model_card"]

MODEL_CARD = "csgpt.json"
KIND = "csgpt-model"


def _versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    found = {}
    for name in ("csgpt", "torch", "transformers", "tokenizers", "accelerate", "peft"):
        with contextlib.suppress(PackageNotFoundError):
            found[name] = version(name)
    return found


def data_sources(data_dir: str | Path) -> list[dict[str, Any]] | None:
    """The sources of a dataset folder, as a model card records them; None when ``dataset.json`` names none."""
    manifest = Path(data_dir) / "dataset.json"
    try:
        built = json.loads(manifest.read_text())
    except (OSError, ValueError):
        return None
    sources = built.get("summary", {}).get("sources")
    if not isinstance(sources, dict) or not sources:
        return None
    total = sum(s.get("train_rows", 0) for s in sources.values())
    keys = ("name", "kind", "weight", "licence", "parts", "subparts", "train_rows")
    return [
        {**{k: s.get(k) for k in keys}, "train_share": round(s.get("train_rows", 0) / total, 4) if total else None}
        for s in sources.values()
    ]


def write_model_card(folder: str | Path, card: dict[str, Any]) -> Path:
    """Write ``csgpt.json`` (atomically), adding the kind, the prompt format, the package versions and,
    when the card's ``data`` names a dataset folder (``path``), that dataset's sources and licences."""
    path = Path(folder) / MODEL_CARD
    data = card.get("data")
    if isinstance(data, dict) and data.get("path") and "sources" not in data:
        sources = data_sources(data["path"])
        if sources is not None:
            card = {**card, "data": {**data, "sources": sources}}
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
