"""Shipping a trained model as a default: the files completion needs, its numbers, and a readable card.

Copies weights, configs and tokenizer of a ``csgpt train`` folder (not its checkpoints), adds to
``csgpt.json`` the Table 1 numbers that ``csgpt evaluate`` measured for it, and writes
``README.md``: data, configuration, tokens seen, training time and those numbers.

    python -m csgpt.evaluate.ship MODEL_DIR DEST --evaluation EVAL_DIR [--evaluation EVAL_DIR ...] [--tag no_text]
    python -m csgpt.evaluate.ship EDIT_MODEL_DIR DEST --edit-evaluation EVAL_DIR

Several evaluations (the real test split's pairs in one folder, the synthetic one's in another)
are taken together: the card's Table 1 is over all their pairs, with a column per source. An edit
model's card holds the figures of ``csgpt evaluate --task edit`` instead.
"""

from __future__ import annotations

import argparse
import json
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from csgpt.errors import CsgptError
from csgpt.evaluate.edits import report_lines
from csgpt.evaluate.report import source_table, table1
from csgpt.evaluate.run import RECORDS
from csgpt.evaluate.summary import summarize
from csgpt.train.model_card import MODEL_CARD, read_model_card

__all__ = ["SHIPPED_FILES", "ship_model"]

SHIPPED_FILES = (
    "model.safetensors",
    "config.json",
    "generation_config.json",
    "tokenizer.json",
    "tokenizer_config.json",
    "special_tokens_map.json",
    "train_log.jsonl",
    "loss.png",
)


def _records(folder: Path, tag: str) -> list[dict[str, Any]]:
    records = [json.loads(line) for line in (folder / RECORDS).read_text().splitlines()]
    mine = [r for r in records if r["model"] == tag]
    if not mine:
        tags = ", ".join(sorted({r["model"] for r in records}))
        raise CsgptError(f"{folder}: no records of model {tag!r}; its models are tagged {tags}: name one with --tag")
    return mine


def _evaluation(folders: Sequence[Path], tag: str) -> dict[str, Any]:
    """The numbers of ``tag``'s records in every folder together; ``run`` is the first folder's run."""
    records = [r for folder in folders for r in _records(folder, tag)]
    runs = [json.loads((folder / "run.json").read_text()) for folder in folders]
    summary = summarize(records, model=tag)
    out = {"run": runs[0], "table1": summary["table1"], "table3": summary["table3"]["models"][tag]}
    if len(runs) > 1:
        out["runs"] = runs
    if summary["by_source"]:
        out["by_source"] = summary["by_source"]
    return out


def _lineage(base: str | None) -> str:
    """What the base model was itself fine-tuned from, as its own card says (``" (itself from X)"``), or ""."""
    if base is None or not (Path(base) / "csgpt.json").is_file():
        return ""
    before = json.loads((Path(base) / "csgpt.json").read_text()).get("config", {}).get("base_model")
    return f" (itself fine-tuned from `{before}`)" if before else ""


def _about(card: dict[str, Any]) -> list[str]:
    if card.get("task") == "edit":
        return [
            "# csgpt default model: edit",
            "",
            f"A Llama-style causal LM fine-tuned with `csgpt train` from `{card['config'].get('base_model')}`"
            + _lineage(card["config"].get("base_model")),
            "on edit rows (`csgpt dataset --edits`, `--removals`, `--holes`); `csgpt edit` uses it when no `--model`",
            "is given.",
        ]
    base = card["config"].get("base_model")
    how = "trained from scratch with `csgpt train`"
    if base:
        how = f"trained further with `csgpt train` from `{base}` (the model that folder held then)"
    return [
        f"# csgpt default model: {'text' if card['prompt']['with_text'] else 'no text'}",
        "",
        f"A Llama-style causal LM {how} on the project's own corpus;",
        "`csgpt complete` uses it when no `--model` is given"
        + (" and a `--text` is." if card["prompt"]["with_text"] else " and no `--text` is."),
    ]


def _card_text(card: dict[str, Any]) -> str:
    config, training, data = card["config"], card["training"], card.get("data", {})
    evaluation = card.get("evaluation")
    lines = [
        *_about(card),
        "",
        "## Data",
        "",
        "```json",
        json.dumps(data, indent=1, sort_keys=True),
        "```",
        "",
        "## Training",
        "",
        f"- preset `{config['preset']}`: hidden {config['hidden_size']}, {config['num_layers']} layers, "
        f"{config['num_heads']} heads, vocabulary {config['vocab_size']}, context {config['context_length']}",
        f"- {training.get('parameters', 0):,} parameters; {training.get('steps')} steps of batch "
        f"{config['batch_size']}; "
        f"{training.get('tokens_seen', 0):,} tokens seen; {training.get('wall_seconds', 0) / 60:.0f} minutes",
        f"- final eval loss {training.get('eval_loss')}",
        "- prompt format "
        f"{card['prompt_format']} (fingerprint `{card['prompt'].get('fingerprint')}`), with text: "
        f"{card['prompt']['with_text']}",
        "",
    ]
    if evaluation:
        options = evaluation["run"]["options"]
        decoding = options.get("decoding", options)  # reports before the decoding settings had one owner: flat
        lines += [
            "## Evaluation (`csgpt evaluate`)",
            "",
            f"{evaluation['table1']['pairs']} pairs of the test split (drawn with seed {decoding['seed']}), "
            f"{decoding['num_candidates']} candidates each at temperature {decoding['temperature']}, "
            "under the grammar.",
            "",
            *table1({"table1": evaluation["table1"]}),
            "",
        ]
        if evaluation.get("by_source"):
            lines += ["By source (the real sources together in `real`):", "", *source_table(evaluation), ""]
    edits = card.get("edit_evaluation")
    if edits:
        decoding = edits["decoding"]
        lines += [
            "## Evaluation (`csgpt evaluate --task edit`)",
            "",
            f"{edits['edits']} edits of the {edits['split']} split, {decoding['num_candidates']} candidates each at "
            f"temperature {decoding['temperature']}, time limit {decoding['time_limit']:g} s.",
            "",
            *report_lines(edits),
            "",
        ]
    return "\n".join(lines)


def ship_model(
    model_dir: str | Path,
    dest: str | Path,
    evaluation: str | Path | Sequence[str | Path] | None,
    tag: str,
    edit_evaluation: str | Path | None = None,
) -> Path:
    """Copy a model into ``dest`` with its evaluation in ``csgpt.json`` and a ``README.md``.

    ``evaluation`` is a ``csgpt evaluate`` folder, or several taken together (see the module's docstring);
    ``edit_evaluation`` one of ``csgpt evaluate --task edit``, which makes the card an edit model's.

    Raises:
        CsgptError: the model folder is incomplete, or the evaluation has no records of ``tag``.
    """
    src, out = Path(model_dir), Path(dest)
    card = read_model_card(src)
    tmp = out.with_name(out.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    for name in SHIPPED_FILES:
        if (src / name).exists():
            shutil.copy2(src / name, tmp / name)
    if not (tmp / "model.safetensors").exists():
        raise CsgptError(f"{src}: no model.safetensors")
    if evaluation is not None:
        folders = [evaluation] if isinstance(evaluation, (str, Path)) else list(evaluation)
        card["evaluation"] = _evaluation([Path(f) for f in folders], tag)
    if edit_evaluation is not None:
        from csgpt.script.edits import EDIT_PROMPT_FORMAT

        card["task"] = "edit"
        card["edit_prompt_format"] = EDIT_PROMPT_FORMAT  # the prompts its evaluation was made with
        card["edit_evaluation"] = json.loads((Path(edit_evaluation) / "report.json").read_text())
    (tmp / MODEL_CARD).write_text(json.dumps(card, indent=1, sort_keys=True) + "\n")
    (tmp / "README.md").write_text(_card_text(card))
    shutil.rmtree(out, ignore_errors=True)
    tmp.rename(out)
    return out


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("model", help="a `csgpt train` output folder")
    parser.add_argument("dest", help="where to put the shipped model (replaced)")
    parser.add_argument(
        "--evaluation",
        action="append",
        help="a `csgpt evaluate` output folder that evaluated this model; may be repeated (taken together)",
    )
    parser.add_argument("--edit-evaluation", help="a `csgpt evaluate --task edit` output folder (an edit model)")
    parser.add_argument("--tag", help="the model's tag in the evaluation (default: text or no_text, from its card)")
    args = parser.parse_args(argv)
    try:
        tag = args.tag or ("text" if read_model_card(args.model)["prompt"]["with_text"] else "no_text")
        out = ship_model(args.model, args.dest, args.evaluation, tag, args.edit_evaluation)
    except CsgptError as e:
        raise SystemExit(f"ship: {e}") from None
    size = sum(p.stat().st_size for p in out.iterdir())
    print(f"shipped {args.model} to {out} ({size / 1e6:.1f} MB)")


if __name__ == "__main__":
    main()
