"""``csgpt evaluate``: complete every pair of a split with the completion command's decoding, then report.

Each pair is completed by :func:`csgpt.complete.complete` (grammar, ``k`` candidates, checks);
the completion measured is the one the command would return, or, when no candidate passed, the
most likely candidate (so failures count against the model instead of vanishing). Records go to
``records.jsonl`` as they are made, one line per pair and model: a stopped evaluation started again
with the same settings skips what is there; with other settings it refuses, rather than mixing runs.

With ``text_phrasing="heldout"`` a text model is prompted with each pair's text written in a
held-out phrasing (:data:`csgpt.annotate.phrasings.HELDOUT`: words, orders and sentences the
training phrasings never produce), and text following is judged against the pair's own text,
the describer's note. Such pairs must hold the describer's note (the test split of ``csgpt
annotate``, with or without ``--phrasings train``); the run refuses pairs whose text is not.
"""

from __future__ import annotations

import hashlib
import json
import random
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

from csgpt.annotate.annotate import describe_row
from csgpt.annotate.following import text_following_cells
from csgpt.annotate.phrasings import phrase, row_seed
from csgpt.complete import complete, load_model
from csgpt.complete.settings import DecodingConfig
from csgpt.dataset.build import iter_rows
from csgpt.errors import CsgptError
from csgpt.evaluate.metrics import pair_metrics
from csgpt.evaluate.report import write_report
from csgpt.evaluate.summary import summarize

__all__ = ["RECORDS", "TEXT_PHRASINGS", "EvaluateOptions", "evaluate", "heldout_texts", "select_rows"]

RECORDS = "records.jsonl"
RUN = "run.json"

TextPhrasing = Literal["describer", "heldout"]
TEXT_PHRASINGS: tuple[TextPhrasing, ...] = ("describer", "heldout")
"""What a text model is prompted with: the pair's text, or its held-out phrasing (judged against the text)."""


@dataclass(frozen=True, init=False)
class EvaluateOptions:
    """What is evaluated and how completions are decoded (the completion command's settings).

    Attributes:
        split: the split to complete.
        limit: how many of its pairs, drawn with the decoding seed (None: all).
        decoding: the settings of every completion; its seed draws the sample, and pair ``i``
            is completed with seed ``seed + i``; its time limit holds for each pair.
        text_phrasing: ``describer`` (a text model is prompted with the pair's text) or
            ``heldout`` (with its held-out phrasing; text following is judged against the text).
        sources: only the pairs of these sources, each a source's name (``mfcad``) or kind
            (``real``, ``synthetic``); None: every pair. The sample is drawn from those pairs.

    ``EvaluateOptions(limit=3, num_candidates=2)``: fields of :class:`DecodingConfig` may be given
    by name, replacing those of ``decoding``.
    """

    split: str = "test"
    limit: int | None = None
    decoding: DecodingConfig = field(default_factory=DecodingConfig)
    text_phrasing: TextPhrasing = "describer"
    sources: tuple[str, ...] | None = None

    def __init__(
        self,
        split: str = "test",
        limit: int | None = None,
        decoding: DecodingConfig | None = None,
        text_phrasing: TextPhrasing = "describer",
        sources: Sequence[str] | None = None,
        **settings: Any,
    ) -> None:
        object.__setattr__(self, "split", split)
        object.__setattr__(self, "limit", limit)
        object.__setattr__(self, "decoding", (decoding or DecodingConfig()).with_changes(**settings))
        object.__setattr__(self, "text_phrasing", text_phrasing)
        object.__setattr__(self, "sources", tuple(sources) if sources else None)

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
        if self.text_phrasing not in TEXT_PHRASINGS:
            problems.append(f"--text-phrasing must be one of {', '.join(TEXT_PHRASINGS)}, not {self.text_phrasing!r}")
        if problems:
            raise CsgptError("; ".join(problems))


def select_rows(data_dir: Path, options: EvaluateOptions) -> list[tuple[int, dict[str, Any]]]:
    """The pairs to evaluate, with their index in the split: all, or ``limit`` of them drawn with the seed."""

    rows = list(iter_rows(data_dir, options.split))
    if not rows:
        raise CsgptError(f"{data_dir}: no {options.split} pairs; is it a `csgpt dataset` folder?")
    if options.sources is not None:
        wanted = set(options.sources)
        known: set[str] = {r[k] for r in rows for k in ("source", "source_kind") if r.get(k) is not None}
        if not wanted & known:
            raise CsgptError(
                f"{data_dir}: no {options.split} pairs of {', '.join(sorted(wanted))}; "
                f"its sources are {', '.join(sorted(known)) or 'not recorded'}"
            )
        rows = [r for r in rows if r.get("source") in wanted or r.get("source_kind") in wanted]
    indices = list(range(len(rows)))
    if options.limit is not None and options.limit < len(rows):
        indices = sorted(random.Random(options.seed).sample(indices, options.limit))
    return [(i, rows[i]) for i in indices]


def heldout_texts(rows: Sequence[tuple[int, dict[str, Any]]]) -> dict[int, str]:
    """Each pair's text in a held-out phrasing, by pair index (pairs without text have none).

    Raises:
        CsgptError: pairs whose text is not the describer's note on their output (all named at once),
            since the held-out phrasing is written from that note and judged against it.
    """
    prompts, problems = {}, []
    for i, row in rows:
        text = (row.get("text") or "").strip()
        if not text:
            continue
        try:
            note = describe_row(row)
        except CsgptError as e:
            problems.append(f"pair {i} ({row.get('part_id')}): {e}")
            continue
        if note.text != text:
            problems.append(f"pair {i} ({row.get('part_id')}): {text!r} is not the describer's {note.text!r}")
            continue
        prompts[i] = phrase(note, "heldout", row_seed(row))
    if problems:
        shown = "; ".join(problems[:5]) + (f"; and {len(problems) - 5} more" if len(problems) > 5 else "")
        raise CsgptError(
            f"--text-phrasing heldout needs the describer's notes as texts: {shown}. Annotate the split with "
            "`csgpt annotate DATA --splits SPLIT --overwrite` (training phrasings go on the train split only)"
        )
    return prompts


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
    run = json.loads(json.dumps(run))  # as the file holds it: a tuple of sources reads back as a list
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


def pair_text(row: dict[str, Any], loaded: Any) -> str | None:
    """The text a pair's completion is steered by: the row's, for a text model; None for a no-text model or none."""
    return (row.get("text") or "").strip() or None if loaded.with_text else None


def _measure(
    row: dict[str, Any], index: int, tag: str, loaded: Any, options: EvaluateOptions, prompt: str | None
) -> dict[str, Any]:
    """One pair completed and measured; ``prompt`` is the text the model is given, when not the pair's own."""
    text = pair_text(row, loaded)
    prompt = (prompt or text) if text else None
    start = time.perf_counter()
    decoding = options.decoding.with_changes(seed=options.decoding.seed + index)
    result = complete(row["input"], text=prompt, model=loaded, config=decoding)
    chosen = result.most_likely
    generated = chosen.text if chosen is not None else None
    metrics = pair_metrics(row["input"], row["output"], generated, text=text or "")
    if text is None:
        metrics["text_following"] = None
    # What the choice by the text adds: the score of the answer chosen by log-probability alone.
    likeliest = max((c for c in result.candidates if c.passed), key=lambda c: c.log_prob, default=None)
    metrics["text_following_most_likely"] = (
        text_following_cells(result.input.cells, likeliest.script.cells, text)["score"]
        if text and likeliest is not None and likeliest.script is not None
        else None
    )
    return {
        "model": tag,
        "index": index,
        "part_id": row.get("part_id"),
        "source": row.get("source"),
        "source_kind": row.get("source_kind"),
        "text": text,
        "prompt_text": prompt,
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
    texted = options.text_phrasing == "heldout" and any(m.with_text for _, m in loaded)
    prompts = heldout_texts(rows) if texted else {}
    settings = asdict(options)
    for name, default in (("text_phrasing", "describer"), ("sources", None)):
        if settings[name] == default:  # as before the option: folders of earlier runs still resume
            del settings[name]
    run: dict[str, Any] = {
        "data": str(data.resolve()),
        "dataset_json_sha256": _file_hash(data / "dataset.json"),
        "options": settings,
        "models": {tag: _model_identity(m) for tag, m in loaded},
    }
    done = _start(out, run)
    todo = [(tag, m, i, row) for tag, m in loaded for i, row in rows if (tag, i) not in done]
    start = time.perf_counter()
    with (out / RECORDS).open("a") as f:
        for tag, m, i, row in tqdm(todo, desc="evaluate", unit="pair", disable=not progress, dynamic_ncols=True):
            record = _measure(row, i, tag, m, options, prompts.get(i))
            f.write(json.dumps(record) + "\n")
            f.flush()
            done[tag, i] = record
    records = list(done.values())
    first = loaded[0][0]
    summary = {**summarize(records, model=first), "text_phrasing": options.text_phrasing}
    seconds = sum(r["seconds"] for r in records)
    identity = {
        **{f"model ({tag})": run["models"][tag] for tag, _ in loaded},
        "data": run["data"],
        "dataset.json sha256": run["dataset_json_sha256"],
        "split": options.split,
        "sources": "all" if options.sources is None else ", ".join(options.sources),
        "pairs": len(rows),
        "sample": "all" if options.limit is None else f"{len(rows)} drawn with seed {options.seed}",
        "text phrasing": (
            "heldout: a text model is prompted with a held-out phrasing of each text, judged against the text"
            if options.text_phrasing == "heldout"
            else "describer: a text model is prompted with each pair's text"
        ),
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
