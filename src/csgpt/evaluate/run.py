"""``csgpt evaluate``: complete every pair of a split with the completion command's decoding, then report.

Each pair is completed by :func:`csgpt.complete.complete` (grammar, ``k`` candidates, checks);
the completion measured is the one the command would return, or, when no candidate passed, the
most likely candidate (so failures count against the model instead of vanishing). Records go to
``records.jsonl`` as they are made, one line per pair and model: a stopped evaluation started again
with the same settings skips what is there; with other settings it refuses, rather than mixing runs.
"""

from __future__ import annotations

import hashlib
import json
import random
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from csgpt.complete import complete, load_model
from csgpt.complete.settings import DecodingConfig
from csgpt.dataset.build import iter_rows
from csgpt.errors import CsgptError
from csgpt.evaluate.metrics import pair_metrics
from csgpt.evaluate.report import write_report
from csgpt.evaluate.summary import summarize

__all__ = ["RECORDS", "EvaluateOptions", "evaluate", "select_rows"]

RECORDS = "records.jsonl"
RUN = "run.json"


@dataclass(frozen=True, init=False)
class EvaluateOptions:
    """What is evaluated and how completions are decoded (the completion command's settings).

    Attributes:
        split: the split to complete.
        limit: how many of its pairs, drawn with the decoding seed (None: all).
        decoding: the settings of every completion; its seed draws the sample, and pair ``i``
            is completed with seed ``seed + i``; its time limit holds for each pair.

    ``EvaluateOptions(limit=3, num_candidates=2)``: fields of :class:`DecodingConfig` may be given
    by name, replacing those of ``decoding``.
    """

    split: str = "test"
    limit: int | None = None
    decoding: DecodingConfig = field(default_factory=DecodingConfig)

    def __init__(
        self, split: str = "test", limit: int | None = None, decoding: DecodingConfig | None = None, **settings: Any
    ) -> None:
        object.__setattr__(self, "split", split)
        object.__setattr__(self, "limit", limit)
        object.__setattr__(self, "decoding", (decoding or DecodingConfig()).with_changes(**settings))

    @property
    def seed(self) -> int:
        return self.decoding.seed

    def check(self) -> None:
        """Raise once for every problem at the same time.

        Raises:
            CsgptError: the options out of range, each with its flag.
        """
        problems = self.decoding.problems()
        if self.limit is not None and self.limit < 1:
            problems.insert(0, "--limit must be at least 1")
        if problems:
            raise CsgptError("; ".join(problems))


def select_rows(data_dir: Path, options: EvaluateOptions) -> list[tuple[int, dict[str, Any]]]:
    """The pairs to evaluate, with their index in the split: all, or ``limit`` of them drawn with the seed."""

    rows = list(iter_rows(data_dir, options.split))
    if not rows:
        raise CsgptError(f"{data_dir}: no {options.split} pairs; is it a `csgpt dataset` folder?")
    indices = list(range(len(rows)))
    if options.limit is not None and options.limit < len(rows):
        indices = sorted(random.Random(options.seed).sample(indices, options.limit))
    return [(i, rows[i]) for i in indices]


def _file_hash(path: Path) -> str | None:
    if not path.exists():
        return None
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()[:16]


def _model_identity(loaded: Any) -> dict[str, Any]:
    card = loaded.card
    return {
        "folder": str(loaded.folder),
        "weights_sha256": _file_hash(loaded.folder / "model.safetensors"),
        "preset": card.get("config", {}).get("preset"),
        "with_text": loaded.with_text,
        "parameters": card.get("training", {}).get("parameters"),
        "tokens_seen": card.get("training", {}).get("tokens_seen"),
    }


def _start(out: Path, run: dict[str, Any]) -> dict[tuple[str, int], dict[str, Any]]:
    """Records already made by this same run; refuses a folder that holds another run's."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / RUN
    if path.exists():
        before = json.loads(path.read_text())
        if before != run:
            raise CsgptError(
                f"{out} holds an evaluation with other settings ({path}); give another -o, or delete the folder"
            )
    else:
        path.write_text(json.dumps(run, indent=1, sort_keys=True) + "\n")
    done: dict[tuple[str, int], dict[str, Any]] = {}
    records = out / RECORDS
    if records.exists():
        lines = records.read_text().splitlines()
        good = []
        for line in lines:
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                break  # a line cut by a kill: drop it and what follows, they are done again
            good.append(line)
            done[record["model"], record["index"]] = record
        if len(good) < len(lines):
            records.write_text("".join(line + "\n" for line in good))
    return done


def _measure(row: dict[str, Any], index: int, tag: str, loaded: Any, options: EvaluateOptions) -> dict[str, Any]:
    text = (row.get("text") or "").strip() or None if loaded.with_text else None
    start = time.perf_counter()
    decoding = options.decoding.with_changes(seed=options.decoding.seed + index)
    result = complete(row["input"], text=text, model=loaded, config=decoding)
    chosen = result.most_likely
    generated = chosen.text if chosen is not None else None
    metrics = pair_metrics(row["input"], row["output"], generated, text=text or "")
    if text is None:
        metrics["text_following"] = None
    return {
        "model": tag,
        "index": index,
        "part_id": row.get("part_id"),
        "source": row.get("source"),
        "source_kind": row.get("source_kind"),
        "text": text,
        "passed": result.best is not None,
        "timed_out": result.timed_out,
        "rejected": result.rejected,
        "candidates": len(result.candidates),
        "seconds": round(time.perf_counter() - start, 3),
        "generated": generated,
        **metrics,
    }


def evaluate(
    data_dir: str | Path,
    out_dir: str | Path,
    models: Sequence[tuple[str, str | Path | None]] = (("no_text", None),),
    options: EvaluateOptions = EvaluateOptions(),  # noqa: B008 (a frozen value)
    progress: bool = True,
) -> dict[str, Any]:
    """Evaluate one or more models on the same pairs and write the report.

    Args:
        data_dir: a dataset folder.
        out_dir: where ``report.md``, ``report.json``, the figures and ``records.jsonl`` go.
        models: (tag, model folder or None for the default) pairs; tags ``no_text`` and ``text``
            fill Table 3's two columns. The first model's numbers make Table 1 and the figures.
        options: the split, the sample and the decoding settings.
        progress: show a progress bar with pairs/s.

    Returns:
        The summary (:func:`csgpt.evaluate.summary.summarize`) of the first model.

    Raises:
        CsgptError: bad options, no pairs, a missing model, or a folder holding another run.
    """
    from tqdm import tqdm

    options.check()
    data, out = Path(data_dir), Path(out_dir)
    if not models:
        raise CsgptError("evaluate needs at least one model")
    loaded = [(tag, load_model(m, with_text=tag == "text")) for tag, m in models]
    rows = select_rows(data, options)
    run = {
        "data": str(data.resolve()),
        "dataset_json_sha256": _file_hash(data / "dataset.json"),
        "options": asdict(options),
        "models": {tag: _model_identity(m) for tag, m in loaded},
    }
    done = _start(out, run)
    todo = [(tag, m, i, row) for tag, m in loaded for i, row in rows if (tag, i) not in done]
    start = time.perf_counter()
    with (out / RECORDS).open("a") as f:
        for tag, m, i, row in tqdm(todo, desc="evaluate", unit="pair", disable=not progress, dynamic_ncols=True):
            record = _measure(row, i, tag, m, options)
            f.write(json.dumps(record) + "\n")
            f.flush()
            done[tag, i] = record
    records = list(done.values())
    first = loaded[0][0]
    summary = summarize(records, model=first)
    seconds = sum(r["seconds"] for r in records)
    identity = {
        **{f"model ({tag})": run["models"][tag] for tag, _ in loaded},
        "data": run["data"],
        "dataset.json sha256": run["dataset_json_sha256"],
        "split": options.split,
        "pairs": len(rows),
        "sample": "all" if options.limit is None else f"{len(rows)} drawn with seed {options.seed}",
        "decoding": {
            "grammar": True,
            **options.decoding.to_dict(),
            "seed": f"{options.seed} + pair index",
            "time_limit": f"{options.decoding.time_limit:g} s per pair",
        },
        "completion seconds (all records)": round(seconds, 1),
        "this run's wall seconds": round(time.perf_counter() - start, 1),
        "pairs per second": round(len(records) / seconds, 3) if seconds else None,
    }
    write_report(summary, out, identity)
    return summary
