"""Shared fixtures: a tiny data folder from the project's example parts, and a tiny training config."""

from __future__ import annotations

import pytest

from csgpt.dataset.build import DatasetOptions, build_dataset, iter_rows
from csgpt.examples import EXAMPLES
from csgpt.train import TrainConfig, preset
from tests.helpers import write_parts_dir

# A model of a few ten thousand parameters: a few steps take well under a second each on one core.
TINY = dict(
    hidden_size=32,
    intermediate_size=64,
    num_layers=2,
    num_heads=2,
    num_kv_heads=2,
    vocab_size=400,
    batch_size=4,
    lr=5e-3,
    warmup_steps=2,
    eval_max_examples=16,
    log_steps=1,
    progress=False,
)


@pytest.fixture(scope="session")
def data_dir(tmp_path_factory):
    """Pairs of the six example parts; three of them (12 pairs) in the test split."""
    pytest.importorskip("pyarrow")
    root = tmp_path_factory.mktemp("train-data")
    parts = write_parts_dir(root / "parts", {name: build().cells for name, build in EXAMPLES.items()})
    options = DatasetOptions(variant="cut_order", max_orderings=6, test_percent=30, workers=1)
    build_dataset(parts, root / "data", options, progress=False)
    return root / "data"


@pytest.fixture(scope="session")
def rows(data_dir):
    return list(iter_rows(data_dir, "train"))


def tiny_config(**overrides) -> TrainConfig:
    return preset("tiny", **{**TINY, **overrides})
