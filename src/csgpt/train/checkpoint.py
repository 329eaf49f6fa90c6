"""Checkpoints: the trainable weights, optimizer, scheduler, random state and progress of a run.

A checkpoint is a folder ``checkpoints/step-000500/`` written under a temporary name and renamed
when complete, so a run stopped while saving leaves the previous checkpoints intact::

    trainable.safetensors   the weights that train (all of them, or LoRA's)
    optimizer.pt            optimizer and scheduler state
    rng.pt                  python, numpy and torch (CPU and CUDA) random state
    state.json              step, tokens seen, seconds, config, data identity
"""

from __future__ import annotations

import json
import os
import random
import shutil
from pathlib import Path
from typing import Any

import numpy as np

from csgpt.errors import CsgptError

__all__ = ["latest_checkpoint", "load_checkpoint", "save_checkpoint"]

PREFIX = "step-"


def _folders(out: Path) -> list[Path]:
    root = out / "checkpoints"
    found = [p for p in root.glob(f"{PREFIX}*") if p.is_dir() and (p / "state.json").exists()] if root.exists() else []
    return sorted(found, key=lambda p: int(p.name.removeprefix(PREFIX)))


def latest_checkpoint(out: str | Path) -> Path | None:
    """The newest complete checkpoint under ``out/checkpoints``, or None."""
    folders = _folders(Path(out))
    return folders[-1] if folders else None


def _trainable_state(model: Any) -> dict[str, Any]:
    return {n: p.detach().cpu().contiguous() for n, p in model.named_parameters() if p.requires_grad}


def save_checkpoint(
    out: str | Path, model: Any, optimizer: Any, scheduler: Any, state: dict[str, Any], keep: int
) -> Path:
    """Write a checkpoint of an unwrapped model, then delete all but the ``keep`` newest."""
    import torch
    from safetensors.torch import save_file

    root = Path(out) / "checkpoints"
    final = root / f"{PREFIX}{state['step']:06d}"
    tmp = root / f".{final.name}.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    save_file(_trainable_state(model), str(tmp / "trainable.safetensors"))
    torch.save({"optimizer": optimizer.state_dict(), "scheduler": scheduler.state_dict()}, tmp / "optimizer.pt")
    rng = {"python": random.getstate(), "numpy": np.random.get_state(), "torch": torch.get_rng_state()}
    if torch.cuda.is_available():
        rng["cuda"] = torch.cuda.get_rng_state_all()
    torch.save(rng, tmp / "rng.pt")
    (tmp / "state.json").write_text(json.dumps(state, indent=1, sort_keys=True) + "\n")
    if final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)
    for old in _folders(Path(out))[: -max(1, keep)]:
        shutil.rmtree(old)
    return final


def load_checkpoint(folder: Path, model: Any, optimizer: Any, scheduler: Any) -> dict[str, Any]:
    """Restore a checkpoint into an unwrapped model and the optimizer and scheduler; returns its state.

    Raises:
        CsgptError: the checkpoint's weights do not fit the model (another config or base model).
    """
    import torch
    from safetensors.torch import load_file

    weights = load_file(str(folder / "trainable.safetensors"))
    expected = set(_trainable_state(model))
    if set(weights) != expected:
        raise CsgptError(
            f"{folder}: its weights do not match this model ({len(set(weights) ^ expected)} names differ); "
            "resume with the config the run started with"
        )
    with torch.no_grad():
        params = dict(model.named_parameters())
        for name, value in weights.items():
            params[name].copy_(value)
    saved = torch.load(folder / "optimizer.pt", weights_only=False)
    optimizer.load_state_dict(saved["optimizer"])
    scheduler.load_state_dict(saved["scheduler"])
    rng = torch.load(folder / "rng.pt", weights_only=False)
    random.setstate(rng["python"])
    np.random.set_state(rng["numpy"])
    torch.set_rng_state(rng["torch"])
    if "cuda" in rng and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(rng["cuda"])
    state: dict[str, Any] = json.loads((folder / "state.json").read_text())
    return state
