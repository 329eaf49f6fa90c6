import json

import pytest

from csgpt.examples import EXAMPLES
from tests.helpers import write_parts_dir
from tests.train.conftest import TINY

pytest.importorskip("torch")
pytest.importorskip("xgrammar")
pytest.importorskip("pyarrow")


def test_ablation_trains_and_evaluates_each_variant_on_one_split(tmp_path):
    from csgpt.evaluate.ablation import run_ablation
    from csgpt.evaluate.run import EvaluateOptions

    parts = write_parts_dir(tmp_path / "parts", {n: b().cells for n, b in EXAMPLES.items()})
    steps = {**TINY, "max_steps": 2, "save_steps": 2, "eval_steps": 2}
    options = EvaluateOptions(limit=2, num_candidates=1, max_new_tokens=16)
    path = run_ablation(parts, tmp_path / "out", ("none", "cut"), steps, options, test_percent=30, progress=False)
    table = path.read_text()
    assert "none (this run)" in table and "cut (paper)" in table
    numbers = json.loads((tmp_path / "out" / "ablation.json").read_text())
    assert sorted(numbers["variants"]) == ["cut", "none"]
    assert numbers["variants"]["none"]["pairs"] == numbers["variants"]["cut"]["pairs"] == 2
    # Both models were evaluated on the same pairs, those of the order dataset.
    runs = [json.loads((tmp_path / "out" / f"eval-{v}" / "run.json").read_text()) for v in ("none", "cut")]
    assert runs[0]["data"] == runs[1]["data"] and runs[0]["data"].endswith("data-order")
    assert (tmp_path / "out" / "model-none" / "csgpt.json").exists()
