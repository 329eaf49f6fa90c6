"""A tiny model trained for a few steps on the example parts: real, and fast to sample from."""

from __future__ import annotations

import pytest

from tests.train.conftest import data_dir, rows, tiny_config  # noqa: F401  (fixtures shared with the training tests)

pytest.importorskip("torch")
pytest.importorskip("xgrammar")


@pytest.fixture(scope="session")
def model_dir(data_dir, tmp_path_factory):  # noqa: F811
    from csgpt.train import train

    out = tmp_path_factory.mktemp("complete-model")
    train(data_dir, out, tiny_config(max_steps=20, save_steps=20, eval_steps=20, with_text=False))
    return out


@pytest.fixture(scope="session")
def model(model_dir):
    from csgpt.complete import load_model

    return load_model(model_dir)
