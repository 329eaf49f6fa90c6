"""``csgpt train DATA -o MODEL --preset tiny|small|deepseek-coder-1.3b``: train a completion model.

Every field of :class:`csgpt.train.TrainConfig` is a flag (``--hidden-size``, ``--lr``,
``--text/--no-text``, ``--lora/--no-lora``...); a flag given replaces the preset's value. Under
``accelerate launch -m csgpt train ...`` the same command trains on several GPUs.
"""

from __future__ import annotations

import argparse
from typing import Any

from csgpt.cli.flags import add_config_flags, given_fields
from csgpt.train.presets import PRESETS, TrainConfig

__all__ = ["add_parser", "config_from"]


def _add_config_flags(p: argparse.ArgumentParser) -> None:
    group = p.add_argument_group("settings (each replaces the preset's value)")
    add_config_flags(group, TrainConfig, PRESETS["tiny"], label="tiny", skip=("preset",))


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "train",
        help="train a completion model on a dataset (Hugging Face transformers)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("data", help="a dataset folder written by `csgpt dataset` (train-*.parquet, test-*.parquet)")
    p.add_argument("-o", "--output", required=True, help="the model folder to write")
    p.add_argument("--preset", choices=tuple(PRESETS), default="tiny", help="starting values of every setting")
    p.add_argument("--resume", action="store_true", help="continue from the newest checkpoint in the model folder")
    _add_config_flags(p)
    p.set_defaults(run=run)


def config_from(args: argparse.Namespace) -> TrainConfig:
    """The preset with the flags given on the command line applied.

    Raises:
        CsgptError: the settings cannot work together (every problem at once).
    """
    from csgpt.train import preset

    given = given_fields(args, TrainConfig)
    given.pop("preset", None)
    config = preset(args.preset, **given)
    config.check()
    return config


def run(args: argparse.Namespace) -> int:
    from csgpt.train import train

    result = train(args.data, args.output, config_from(args), resume=args.resume)
    eval_loss = "no test split" if result.eval_loss is None else f"{result.eval_loss:.4f}"
    print(
        f"trained {result.steps} steps on {result.examples} pairs ({result.too_long} too long, left out); "
        f"{result.tokens_seen} tokens at {result.tokens_per_second:.0f} tokens/s; eval loss {eval_loss}; "
        f"model: {result.output_dir} (csgpt.json, loss.png)"
    )
    return 0
