"""Training throughput: csgpt's loop against a plain transformers Trainer, and per preset.

Both train the same model (the tiny preset's architecture, the same seed) on the same encoded
pairs of a dataset folder, with the same batch size, optimizer and schedule. Throughput is real
(non-padding) tokens per second of a training step (forward, backward, optimizer); a run's rate
is the median of its steps, the first few left out. The runs alternate, and the ratio csgpt /
Trainer is the median over rounds of the ratio of runs made one after the other, so that other
work on a shared machine weighs on both sides alike (target: at least 1.0). The Trainer runs twice: as it comes
(random batches, padded to the longest) and with ``train_sampling_strategy="group_by_length"``,
its own length grouping. Then csgpt's tokens/s for the tiny and small presets, and how long
each preset's steps take at that rate.

    python bench/train_speed.py DATA [--rows 2000] [--steps 16] [--repeats 3] [--presets tiny,small] [--threads 2]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

RATIO_TARGET = 1.0


def subset(data: Path, rows: int, dest: Path) -> Path:
    """A dataset folder with ``rows`` train pairs (evenly spread over the split) and a tenth as many test pairs."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    dest.mkdir(parents=True, exist_ok=True)
    for split, n in (("train", rows), ("test", max(1, rows // 10))):
        shards = sorted(data.glob(f"{split}-*.parquet"))
        if not shards:
            continue
        table = pa.concat_tables(pq.read_table(s) for s in shards)
        stride = max(1, table.num_rows // n)
        pq.write_table(table.take(list(range(0, table.num_rows, stride))[:n]), dest / f"{split}-00000-of-00001.parquet")
    if (data / "dataset.json").exists():
        (dest / "dataset.json").write_bytes((data / "dataset.json").read_bytes())
    return dest


def step_rates(records: list[tuple[int, float]], skip: int) -> list[float]:
    """Tokens per second of each (tokens, seconds) step, leaving out the first ``skip``."""
    return [t / s for t, s in records[skip:] or records]


def csgpt_rates(data: Path, config: Any, skip: int) -> list[float]:
    from csgpt.train.loop import LOG, train

    with tempfile.TemporaryDirectory() as out:
        train(data, out, config)
        log = [json.loads(line) for line in (Path(out) / LOG).read_text().splitlines()]
    steps = [r for r in log if "loss" in r]
    tokens = [b["tokens_seen"] - a["tokens_seen"] for a, b in zip([{"tokens_seen": 0}, *steps], steps)]
    return step_rates([(t, t / r["tokens_per_second"]) for t, r in zip(tokens, steps)], skip)


def trainer_rates(examples: list[Any], config: Any, tokenizer: Any, grouped: bool, skip: int) -> list[float]:
    import torch
    from accelerate.utils import set_seed
    from transformers import DataCollatorForSeq2Seq, Trainer, TrainerCallback, TrainingArguments

    from csgpt.train.model import build_model

    dataset = [{"input_ids": list(e.input_ids), "labels": list(e.labels)} for e in examples]
    pad = DataCollatorForSeq2Seq(tokenizer, padding="longest", label_pad_token_id=-100)
    last = {"tokens": 0}

    def collate(features: list[dict[str, Any]]) -> dict[str, Any]:
        batch = pad(features)
        last["tokens"] = int(batch["attention_mask"].sum())
        return batch

    records: list[tuple[int, float]] = []

    class Clock(TrainerCallback):  # type: ignore[misc]
        def on_step_begin(self, *args: Any, **kwargs: Any) -> None:
            self.start = time.perf_counter()

        def on_step_end(self, *args: Any, **kwargs: Any) -> None:
            records.append((last["tokens"], time.perf_counter() - self.start))

    set_seed(config.seed)
    model = build_model(config, tokenizer)
    args = TrainingArguments(
        output_dir=tempfile.mkdtemp(),
        per_device_train_batch_size=config.batch_size,
        max_steps=config.max_steps,
        learning_rate=config.lr,
        lr_scheduler_type="cosine",
        warmup_steps=config.warmup_steps,
        weight_decay=config.weight_decay,
        adam_beta2=0.95,
        max_grad_norm=config.max_grad_norm,
        train_sampling_strategy="group_by_length" if grouped else "random",
        save_strategy="no",
        eval_strategy="no",
        logging_strategy="no",
        report_to=[],
        use_cpu=True,
        disable_tqdm=True,
        dataloader_num_workers=0,
        seed=config.seed,
    )
    torch.set_num_threads(config.threads)
    Trainer(model=model, args=args, train_dataset=dataset, data_collator=collate, callbacks=[Clock()]).train()
    return step_rates(records, skip)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("data", type=Path, help="a dataset folder (csgpt dataset / csgpt build)")
    parser.add_argument("--rows", type=int, default=2000, help="train pairs to use")
    parser.add_argument("--steps", type=int, default=16, help="steps per run")
    parser.add_argument("--skip", type=int, default=3, help="first steps of each run left out of the rate")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each, alternating")
    parser.add_argument("--presets", default="tiny,small", help="presets to time with csgpt's loop")
    parser.add_argument("--preset-steps", type=int, default=8, help="steps per preset run")
    parser.add_argument("--threads", type=int, default=2, help="torch CPU threads")
    args = parser.parse_args()

    from csgpt.train import preset
    from csgpt.train.data import read_split
    from csgpt.train.model import build_tokenizer
    from csgpt.train.prompts import encode_examples

    quiet = dict(progress=False, log_steps=1, eval_steps=10**9, save_steps=10**9, eval_max_examples=8, warmup_steps=2)
    with tempfile.TemporaryDirectory() as tmp:
        data = subset(args.data, args.rows, Path(tmp) / "data")
        config = preset("tiny", max_steps=args.steps, threads=args.threads, **quiet)
        rows = read_split(data, "train")
        tokenizer = build_tokenizer(config, rows)
        encoded = encode_examples(tokenizer, rows, config.with_text, config.context_length)
        examples = [e for e in encoded if e is not None]
        lengths = sorted(len(e) for e in examples)
        print(
            f"{len(examples)} of {len(rows)} pairs fit {config.context_length} tokens "
            f"(median {lengths[len(lengths) // 2]}); batch {config.batch_size}, {args.steps} steps per run, "
            f"first {args.skip} left out, {args.repeats} runs each, {args.threads} threads; "
            f"load average {os.getloadavg()[0]:.1f}"
        )
        rates: dict[str, list[float]] = {"csgpt": [], "Trainer": [], "Trainer, group_by_length": []}
        for _ in range(args.repeats):
            rates["csgpt"].append(statistics.median(csgpt_rates(data, config, args.skip)))
            plain = trainer_rates(examples, config, tokenizer, False, args.skip)
            rates["Trainer"].append(statistics.median(plain))
            grouped = trainer_rates(examples, config, tokenizer, True, args.skip)
            rates["Trainer, group_by_length"].append(statistics.median(grouped))
        for name, runs in rates.items():
            listed = ", ".join(f"{r:.0f}" for r in runs)
            print(f"{name:>26}: {statistics.median(runs):8.0f} tokens/s (runs: {listed})")
        for name in ("Trainer", "Trainer, group_by_length"):
            ratios = [a / b for a, b in zip(rates["csgpt"], rates[name])]
            ratio = statistics.median(ratios)
            verdict = "ok" if ratio >= RATIO_TARGET else "SLOWER"
            listed = ", ".join(f"{r:.2f}" for r in ratios)
            print(f"csgpt / {name}: {ratio:.2f} (rounds: {listed}; target >= {RATIO_TARGET}) {verdict}")

        for name in args.presets.split(","):
            full = preset(name)
            timed = preset(name, max_steps=args.preset_steps, threads=args.threads, **quiet)
            rate = statistics.median(csgpt_rates(data, timed, min(args.skip, args.preset_steps // 2)))
            step_tokens = full.batch_size * full.grad_accum * statistics.mean(lengths)
            hours = full.max_steps * step_tokens / rate / 3600
            print(
                f"preset {name}: {rate:.0f} tokens/s; its {full.max_steps} steps of {full.batch_size} pairs "
                f"take about {hours:.1f} h on these pairs"
            )


if __name__ == "__main__":
    main()
