"""The paper's augmentation ablation (Table 1): one model per variant, all evaluated on one test split.

For each variant (none, cut, order, cut & order) the parts are built into a dataset of that
variant, a model is trained on its train split with the same settings, and every model is
evaluated on the same pairs: the test split of the ``order`` dataset (the split is by part, so
all four datasets hold out the same parts; fixing the pairs too keeps the comparison about the
training data alone). Every stage keeps its output folder, so a stopped run started again
continues (datasets and trainings resume, evaluations skip the pairs they have).

    python -m csgpt.evaluate.ablation PARTS -o OUT [--steps 800] [--limit 200] [--variants none,cut,order,cut_order]
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

if TYPE_CHECKING:
    from csgpt.dataset.orderings import Variant

__all__ = ["run_ablation"]

EVALUATED_ON = "order"


def run_ablation(
    parts_dir: str | Path,
    out_dir: str | Path,
    variants: Sequence[str] = ("none", "cut", "order", "cut_order"),
    train_overrides: dict[str, Any] | None = None,
    options: Any = None,
    test_percent: int = 10,
    progress: bool = True,
) -> Path:
    """Build, train and evaluate each variant; write ``OUT/ablation.md`` and ``ablation.json``.

    Args:
        parts_dir: a ``csgpt convert`` output folder.
        out_dir: where ``data-<variant>/``, ``model-<variant>/``, ``eval-<variant>/`` and the table go.
        variants: the variants to compare.
        train_overrides: fields of the tiny preset to change for every model (e.g. ``max_steps``).
        options: :class:`~csgpt.evaluate.run.EvaluateOptions` of every evaluation.
        test_percent: share of parts held out (the same parts in every variant).
        progress: progress bars.

    Returns:
        The path of ``ablation.md``.
    """
    from csgpt.dataset.build import DatasetOptions, build_dataset
    from csgpt.evaluate.report import write_ablation
    from csgpt.evaluate.run import EvaluateOptions, evaluate
    from csgpt.train import preset, train
    from csgpt.train.checkpoint import latest_checkpoint
    from csgpt.train.model_card import MODEL_CARD

    out = Path(out_dir)
    overrides = {"with_text": False, "progress": progress, **(train_overrides or {})}
    options = options or EvaluateOptions()
    for variant in dict.fromkeys([*variants, EVALUATED_ON]):
        data = out / f"data-{variant}"
        if not (data / "dataset.json").exists():
            build_dataset(
                parts_dir,
                data,
                # A name from the caller: DatasetOptions refuses one that is not a variant.
                DatasetOptions(variant=cast("Variant", variant), test_percent=test_percent),
                progress=progress,
            )
    summaries = {}
    for variant in variants:
        model = out / f"model-{variant}"
        if not (model / MODEL_CARD).exists():
            train(
                out / f"data-{variant}", model, preset("tiny", **overrides), resume=latest_checkpoint(model) is not None
            )
        summaries[variant] = evaluate(
            out / f"data-{EVALUATED_ON}", out / f"eval-{variant}", [(variant, model)], options, progress=progress
        )
    path = write_ablation(summaries, out)
    settings = {"parts": str(parts_dir), "evaluated_on": f"data-{EVALUATED_ON}", "train": overrides}
    (out / "ablation-settings.json").write_text(json.dumps(settings, indent=1, default=str) + "\n")
    return path


def main(argv: Sequence[str] | None = None) -> None:
    from csgpt.evaluate.run import EvaluateOptions

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("parts", help="a `csgpt convert` output folder")
    parser.add_argument("-o", "--output", required=True)
    parser.add_argument("--variants", default="none,cut,order,cut_order")
    parser.add_argument("--steps", type=int, default=800, help="training steps of each tiny model")
    parser.add_argument("--limit", type=int, default=200, help="test pairs evaluated (drawn with --seed)")
    parser.add_argument("--num-candidates", type=int, default=8)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    options = EvaluateOptions(limit=args.limit, seed=args.seed, num_candidates=args.num_candidates)
    steps = {"max_steps": args.steps, "eval_steps": args.steps, "save_steps": max(1, args.steps // 4)}
    path = run_ablation(args.parts, args.output, args.variants.split(","), steps, options)
    print(path.read_text())


if __name__ == "__main__":
    main()
