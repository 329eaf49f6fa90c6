"""The Parquet shards of a dataset: their columns, and writing and reading them."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

__all__ = ["COLUMNS", "iter_rows", "write_shards"]

COLUMNS = (
    "part_id",
    "input",
    "output",
    "reuse",
    "input_cells",
    "output_cells",
    "variant",
    "ordering",
    "cut",
    "text",
    "source",
    "source_kind",
    "subpart",
)
"""A row's columns. ``part_id`` is the source part's id, also for a sub-part of it; ``subpart`` names
the sub-part (``s00``, ``s01``, ...; empty for a whole part); ``source`` and ``source_kind`` say which
source the part came from and whether it is real or synthetic."""


def _schema() -> Any:
    import pyarrow as pa

    types = {"reuse": pa.list_(pa.string()), "input_cells": pa.int32(), "output_cells": pa.int32(),
             "ordering": pa.list_(pa.int32()), "cut": pa.int32()}  # fmt: skip
    return pa.schema([(name, types.get(name, pa.string())) for name in COLUMNS])


def write_shards(out: Path, split: str, rows: list[dict[str, Any]], shard_rows: int) -> list[str]:
    """Write one split's rows as ``SPLIT-00000-of-0000N.parquet`` shards (each atomically); their names."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = _schema()
    count = max(1, -(-len(rows) // shard_rows))
    names = []
    for k in range(count):
        chunk = rows[k * shard_rows : (k + 1) * shard_rows]
        table = pa.Table.from_pylist(chunk, schema=schema)
        name = f"{split}-{k:05d}-of-{count:05d}.parquet"
        tmp = out / f".{name}.tmp"
        pq.write_table(table, tmp, compression="zstd")
        os.replace(tmp, out / name)
        names.append(name)
    return names


def iter_rows(data_dir: str | Path, split: str) -> Iterable[dict[str, Any]]:
    """The rows of one split, shard by shard (for tools that need no ``datasets``)."""
    import pyarrow.parquet as pq

    for shard in sorted(Path(data_dir).glob(f"{split}-*.parquet")):
        yield from pq.read_table(shard).to_pylist()
