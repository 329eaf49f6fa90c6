"""The training data: a dataset folder's splits, its identity, and length-grouped batches.

Batches are drawn per epoch from the seed alone: the examples are shuffled, cut into windows of
:data:`GROUP_BATCHES` batches, each window sorted by length and cut into batches, and the batches
shuffled. Examples in a batch have nearly equal lengths, so little of each batch is padding, and
a resumed run draws the same batches as an uninterrupted one.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from csgpt.errors import CsgptError
from csgpt.train.prompts import IGNORE_INDEX, Example

__all__ = ["GROUP_BATCHES", "collate", "data_identity", "epoch_batches", "read_split"]

GROUP_BATCHES = 64
COLUMNS = ("input", "output", "text")


def _shards(data_dir: Path, split: str) -> list[Path]:
    return sorted(data_dir.glob(f"{split}-*.parquet"))


def read_split(data_dir: str | Path, split: str) -> list[dict[str, Any]]:
    """The rows of one split (``input``, ``output``, ``text``), in shard order; none when it has no shards.

    Raises:
        CsgptError: a shard lacks the ``input`` or ``output`` column.
    """
    import pyarrow.parquet as pq

    rows: list[dict[str, Any]] = []
    for shard in _shards(Path(data_dir), split):
        names = pq.read_schema(shard).names
        missing = [c for c in ("input", "output") if c not in names]
        if missing:
            raise CsgptError(f"{shard}: no column {', '.join(missing)}; make the shards with `csgpt dataset`")
        table = pq.read_table(shard, columns=[c for c in COLUMNS if c in names])
        rows.extend(table.to_pylist())
    return rows


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def data_identity(data_dir: str | Path) -> dict[str, Any]:
    """What names a dataset: the hashes of ``dataset.json`` and of every shard, and the row counts.

    Raises:
        CsgptError: the folder has no train shards.
    """
    folder = Path(data_dir)
    if not _shards(folder, "train"):
        raise CsgptError(
            f"{folder}: no train-*.parquet shards; build them with `csgpt dataset PARTS -o {folder}` "
            f"or `csgpt build STEP... -o {folder}`"
        )
    manifest = folder / "dataset.json"
    identity: dict[str, Any] = {
        "path": str(folder.resolve()),
        "dataset_json_sha256": _sha256(manifest) if manifest.exists() else None,
        "shards": {p.name: _sha256(p) for split in ("train", "test") for p in _shards(folder, split)},
    }
    if manifest.exists():
        summary = json.loads(manifest.read_text()).get("summary", {})
        identity["rows"] = summary.get("rows")
        identity["parts"] = summary.get("parts")
        identity["options"] = json.loads(manifest.read_text()).get("options")
    return identity


def epoch_batches(lengths: Sequence[int], batch_size: int, seed: int, epoch: int) -> list[list[int]]:
    """The batches (lists of example indices) of one epoch, grouped by length; the same for the same arguments."""
    rng = np.random.default_rng([seed, epoch])
    order = rng.permutation(len(lengths))
    window = batch_size * GROUP_BATCHES
    batches: list[list[int]] = []
    for start in range(0, len(order), window):
        chunk = sorted(order[start : start + window].tolist(), key=lambda i: -lengths[i])
        batches.extend(chunk[k : k + batch_size] for k in range(0, len(chunk), batch_size))
    return [batches[i] for i in rng.permutation(len(batches))]


def collate(examples: Sequence[Example], pad_id: int) -> dict[str, Any]:
    """Right-padded tensors ``input_ids``, ``attention_mask`` and ``labels`` for a batch."""
    import torch

    width = max(len(e) for e in examples)
    ids = torch.full((len(examples), width), pad_id, dtype=torch.long)
    labels = torch.full((len(examples), width), IGNORE_INDEX, dtype=torch.long)
    mask = torch.zeros((len(examples), width), dtype=torch.long)
    for row, e in enumerate(examples):
        n = len(e)
        ids[row, :n] = torch.tensor(e.input_ids)
        labels[row, :n] = torch.tensor(e.labels)
        mask[row, :n] = 1
    return {"input_ids": ids, "attention_mask": mask, "labels": labels}
