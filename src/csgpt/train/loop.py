"""A training run, top to bottom: setup, data, model, fit (evaluating and checkpointing), save.

The same code runs on a CPU, one GPU, or several under ``accelerate launch``: accelerate's
:class:`~accelerate.Accelerator` places the model, wraps it for data parallelism and mixed
precision, and syncs gradients; the loop itself draws the batches (every process computes the
same epoch's batches and takes every n-th), so the data order depends on the seed alone and a
resumed run continues exactly where the checkpoint left off.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from contextlib import nullcontext
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from csgpt.errors import CsgptError
from csgpt.train.checkpoint import latest_checkpoint, load_checkpoint, save_checkpoint
from csgpt.train.data import collate, data_identity, epoch_batches, read_split
from csgpt.train.model import build_model, build_tokenizer, count_parameters
from csgpt.train.model_card import MODEL_CARD, write_model_card
from csgpt.train.presets import RESUMABLE_FIELDS, TrainConfig
from csgpt.train.prompts import IGNORE_INDEX, PROMPT_FORMAT, Example, encode_examples, format_fingerprint

__all__ = ["TrainResult", "evaluate", "train"]

LOG = "train_log.jsonl"


@dataclass(frozen=True)
class TrainResult:
    """What a run did (also in the model folder's ``csgpt.json``)."""

    output_dir: Path
    steps: int
    tokens_seen: int
    train_seconds: float
    tokens_per_second: float
    train_loss: float | None
    eval_loss: float | None
    examples: int
    too_long: int


def _resumed_config(saved: TrainConfig, given: TrainConfig) -> TrainConfig:
    changed = [
        f"--{f.name.replace('_', '-')}"
        for f in fields(TrainConfig)
        if f.name not in RESUMABLE_FIELDS and getattr(saved, f.name) != getattr(given, f.name)
    ]
    if changed:
        raise CsgptError(
            f"--resume continues a run with its own settings; these differ from the run's: {', '.join(changed)}; "
            "give the same preset and flags (only step counts, intervals, threads and the progress bar may change)"
        )
    return TrainConfig.from_dict({**saved.to_dict(), **{n: getattr(given, n) for n in RESUMABLE_FIELDS}})


def _precision(config: TrainConfig) -> str:
    if config.mixed_precision != "auto":
        return config.mixed_precision
    import torch

    return "bf16" if torch.cuda.is_available() and torch.cuda.is_bf16_supported() else "no"


def _schedule(config: TrainConfig, total: int) -> Any:
    def factor(step: int) -> float:
        if step < config.warmup_steps:
            return (step + 1) / (config.warmup_steps + 1)
        progress = min(1.0, (step - config.warmup_steps) / max(1, total - config.warmup_steps))
        return config.min_lr_ratio + (1 - config.min_lr_ratio) * 0.5 * (1 + math.cos(math.pi * progress))

    return factor


def _optimizer(model: Any, config: TrainConfig) -> Any:
    import torch

    trainable = [p for p in model.parameters() if p.requires_grad]
    groups = [
        {"params": [p for p in trainable if p.ndim >= 2], "weight_decay": config.weight_decay},
        {"params": [p for p in trainable if p.ndim < 2], "weight_decay": 0.0},
    ]
    return torch.optim.AdamW(groups, lr=config.lr, betas=(0.9, 0.95), eps=1e-8, fused=True)


def _forward(model: Any, batch: dict[str, Any]) -> Any:
    """The loss of a right-padded batch, without an attention mask.

    Under causal attention a real token attends only to the tokens before it, never to the
    padding after it, and the padding carries no labels; so the mask changes nothing but the
    attention kernel (without one, attention runs its causal kernel and builds no mask).
    """
    return model(input_ids=batch["input_ids"], labels=batch["labels"]).loss


def evaluate(model: Any, examples: Sequence[Example], batch_size: int, pad_id: int, accelerator: Any) -> float | None:
    """The mean loss per target token of ``examples`` (each process takes its share), or None when there are none."""
    import torch

    if not examples:
        return None
    order = sorted(range(len(examples)), key=lambda i: len(examples[i]))
    batches = [order[k : k + batch_size] for k in range(0, len(order), batch_size)]
    total = torch.zeros(2, dtype=torch.float64, device=accelerator.device)
    inner = accelerator.unwrap_model(model)
    was_training = inner.training
    inner.eval()
    with torch.no_grad(), accelerator.autocast():
        for ids in batches[accelerator.process_index :: accelerator.num_processes]:
            batch = {k: v.to(accelerator.device) for k, v in collate([examples[i] for i in ids], pad_id).items()}
            loss = _forward(inner, batch)
            n = (batch["labels"] != IGNORE_INDEX).sum()
            total += torch.stack([loss.double() * n, n.double()])
    inner.train(was_training)
    total = accelerator.reduce(total, reduction="sum")
    return float(total[0] / total[1]) if total[1] > 0 else None


def _encode(tokenizer: Any, rows: list[dict[str, Any]], config: TrainConfig) -> tuple[list[Example], int, int]:
    """The examples that fit the context, how many did not, and the shortest length."""
    encoded = [e for e in encode_examples(tokenizer, rows, config.with_text, 1 << 30) if e is not None]
    fit = [e for e in encoded if len(e) <= config.context_length]
    return fit, len(encoded) - len(fit), min((len(e) for e in encoded), default=0)


def _write_curve(out: Path) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    records = [json.loads(line) for line in (out / LOG).read_text().splitlines() if line.strip()]
    train = [(r["step"], r["loss"]) for r in records if "loss" in r]
    evals = [(r["step"], r["eval_loss"]) for r in records if r.get("eval_loss") is not None]
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=100)
    if train:
        ax.plot(*zip(*train), label="train")
    if evals:
        ax.plot(*zip(*evals), "o-", label="eval (test split)")
    ax.set(xlabel="step", ylabel="loss per target token", yscale="log")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "loss.png")
    plt.close(fig)


class _Progress:
    """The log file, the progress bar and the window of steps since the last log line (main process only)."""

    def __init__(self, out: Path, step: int, total: int, accelerator: Any, bar: bool) -> None:
        enabled = accelerator.is_main_process
        self.mean = lambda t: accelerator.reduce(t, reduction="mean")
        self.log = (out / LOG).open("a") if enabled else None
        self.bar = None
        if enabled and bar:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=step, unit="step", desc="train", dynamic_ncols=True)
        self.loss: Any = 0
        self.steps, self.tokens, self.seconds = 0, 0, 0.0

    def step(self, loss: Any, tokens: int, seconds: float) -> None:
        self.loss = self.loss + loss  # a device tensor: no sync until the log line
        self.steps, self.tokens, self.seconds = self.steps + 1, self.tokens + tokens, self.seconds + seconds
        if self.bar is not None:
            self.bar.update()

    def line(self, step: int, lr: float, tokens_seen: int) -> float:
        """Write the window's line (every process calls it); returns the mean loss of all processes."""
        record = {
            "step": step,
            "loss": float(self.mean(self.loss)) / self.steps,  # syncs the device once per log line
            "lr": lr,
            "tokens_per_second": self.tokens / max(self.seconds, 1e-9),
            "tokens_seen": tokens_seen,
        }
        self.write(record)
        if self.bar is not None:
            self.bar.set_postfix(loss=f"{record['loss']:.3f}", tok_s=f"{record['tokens_per_second']:.0f}")
        self.loss, self.steps, self.tokens, self.seconds = 0, 0, 0, 0.0
        return record["loss"]

    def write(self, record: dict[str, Any]) -> None:
        if self.log is not None:
            self.log.write(json.dumps(record) + "\n")
            self.log.flush()

    def close(self) -> None:
        for thing in (self.bar, self.log):
            if thing is not None:
                thing.close()


def _start(out: Path, config: TrainConfig, identity: dict[str, Any], resume: bool) -> tuple[TrainConfig, Path | None]:
    """The config a run goes on with, and the checkpoint it resumes from (None for a fresh run).

    Raises:
        CsgptError: nothing to resume, other data or settings than the run's, or a run already there.
    """
    checkpoint = latest_checkpoint(out)
    if not resume:
        if checkpoint is not None or (out / MODEL_CARD).exists():
            raise CsgptError(
                f"{out} already holds a training run; add --resume to continue it, or train into another -o"
            )
        return config, None
    if checkpoint is None:
        raise CsgptError(f"{out}: no checkpoint to resume; start the run without --resume")
    saved = json.loads((checkpoint / "state.json").read_text())
    if saved["data"]["shards"] != identity["shards"]:
        raise CsgptError(f"{identity['path']}: not the data the run in {out} started on (its shards differ)")
    return _resumed_config(TrainConfig.from_dict(saved["config"]), config), checkpoint


def train(data_dir: str | Path, output_dir: str | Path, config: TrainConfig, resume: bool = False) -> TrainResult:
    """Train a model on a dataset folder and write a self-contained model folder.

    Args:
        data_dir: a folder of ``train-*.parquet`` (and ``test-*.parquet``) shards from ``csgpt dataset``.
        output_dir: the model folder: weights, ``config.json``, tokenizer, ``csgpt.json``,
            ``train_log.jsonl``, ``loss.png`` and ``checkpoints/``.
        config: the settings (see :mod:`csgpt.train.presets`).
        resume: continue from the newest checkpoint in ``output_dir``.

    Raises:
        CsgptError: bad settings, a missing or empty dataset, an output folder that already
            holds a run (without ``resume``) or none to resume, or a base model that cannot be loaded.
    """
    config.check()
    out = Path(output_dir)
    identity = data_identity(data_dir)
    config, checkpoint = _start(out, config, identity, resume)

    import torch
    from accelerate import Accelerator
    from accelerate.utils import set_seed

    torch.set_num_threads(config.threads)
    precision = _precision(config)
    # cpu=True where there is no accelerator: then several processes (torchrun) train with gloo.
    accelerator = Accelerator(mixed_precision=precision, cpu=not torch.accelerator.is_available())
    main, rank, world = accelerator.is_main_process, accelerator.process_index, accelerator.num_processes
    wall_start = time.perf_counter()

    # Data and tokenizer: the main process trains the tokenizer, every process loads it.
    train_rows, test_rows = read_split(data_dir, "train"), read_split(data_dir, "test")
    if main and checkpoint is None:
        out.mkdir(parents=True, exist_ok=True)
        build_tokenizer(config, train_rows).save_pretrained(out)
    accelerator.wait_for_everyone()
    tokenizer = _load_tokenizer(out)
    examples, too_long, shortest = _encode(tokenizer, train_rows, config)
    if not examples:
        raise CsgptError(
            f"{data_dir}: no train pair fits --context-length {config.context_length} (the shortest has {shortest} "
            "tokens); raise --context-length"
        )
    if config.eval_max_examples and len(test_rows) > config.eval_max_examples:
        picked = np.random.default_rng(config.seed).choice(len(test_rows), config.eval_max_examples, replace=False)
        test_rows = [test_rows[i] for i in sorted(picked)]
    eval_examples = _encode(tokenizer, test_rows, config)[0]
    lengths = [len(e) for e in examples]
    per_step = world * config.grad_accum  # batches per optimizer step, all processes together
    steps_per_epoch = len(epoch_batches(lengths, config.batch_size, config.seed, 0)) // per_step
    if steps_per_epoch < 1:
        raise CsgptError(
            f"{len(examples)} examples make fewer batches than one step needs ({world} processes x "
            f"--grad-accum {config.grad_accum}); lower --batch-size or --grad-accum"
        )
    total = config.max_steps or math.ceil(config.epochs * steps_per_epoch)

    # Model, optimizer, schedule, and the checkpoint's state.
    set_seed(config.seed)
    # Full fine-tuning keeps fp32 master weights; LoRA under bf16 freezes the base in bf16.
    model = build_model(config, tokenizer, torch.bfloat16 if config.lora and precision == "bf16" else torch.float32)
    optimizer = _optimizer(model, config)
    scheduler = torch.optim.lr_scheduler.LambdaLR(optimizer, _schedule(config, total))
    model, optimizer = accelerator.prepare(model, optimizer)
    state: dict[str, Any] = {"step": 0, "tokens_seen": 0, "target_tokens_seen": 0, "train_seconds": 0.0}
    state |= {"wall_seconds": 0.0, "resumed_from": [], "eval_loss": None, "train_loss": None}
    if checkpoint is not None:
        state = load_checkpoint(checkpoint, accelerator.unwrap_model(model), optimizer, scheduler)
        state["resumed_from"] = [*state.get("resumed_from", []), state["step"]]
        if main:
            _truncate_log(out / LOG, state["step"])
    wall_before = state["wall_seconds"]

    # Fit: step k takes batches k*per_step .. (k+1)*per_step of its epoch, process r every world-th of them.
    pad_id = tokenizer.pad_token_id
    step = state["step"]
    progress = _Progress(out, step, total, accelerator, config.progress)
    batches: list[list[int]] = []
    batches_epoch = -1
    model.train()
    while step < total:
        epoch, offset = divmod(step, steps_per_epoch)
        if epoch != batches_epoch:
            batches, batches_epoch = epoch_batches(lengths, config.batch_size, config.seed, epoch), epoch
        started = time.perf_counter()
        step_batches = batches[offset * per_step : (offset + 1) * per_step]
        step_loss = torch.zeros((), device=accelerator.device)
        for micro in range(config.grad_accum):
            ids = step_batches[micro * world + rank]
            batch = {k: v.to(accelerator.device) for k, v in collate([examples[i] for i in ids], pad_id).items()}
            with nullcontext() if micro == config.grad_accum - 1 else accelerator.no_sync(model):
                loss = _forward(model, batch)
                accelerator.backward(loss / config.grad_accum)
            step_loss += loss.detach() / config.grad_accum
        if config.max_grad_norm > 0:
            accelerator.clip_grad_norm_(model.parameters(), config.max_grad_norm)
        optimizer.step()
        scheduler.step()
        optimizer.zero_grad(set_to_none=True)
        step += 1
        seconds = time.perf_counter() - started
        tokens = sum(lengths[i] for ids in step_batches for i in ids)
        state["tokens_seen"] += tokens
        state["target_tokens_seen"] += sum(
            len(examples[i]) - examples[i].prompt_length for b in step_batches for i in b
        )
        state["train_seconds"] += seconds
        progress.step(step_loss, tokens, seconds)
        last = step == total
        if step % config.log_steps == 0 or last:
            state["train_loss"] = progress.line(step, float(scheduler.get_last_lr()[0]), state["tokens_seen"])
        if step % config.eval_steps == 0 or last:
            state["eval_loss"] = evaluate(model, eval_examples, config.batch_size, pad_id, accelerator)
            if state["eval_loss"] is not None:
                progress.write({"step": step, "eval_loss": state["eval_loss"]})
        if step % config.save_steps == 0 or last:
            state["step"] = step
            state["wall_seconds"] = wall_before + time.perf_counter() - wall_start
            if main:
                saved = {**state, "config": config.to_dict(), "data": identity}
                save_checkpoint(
                    out, accelerator.unwrap_model(model), optimizer, scheduler, saved, config.save_total_limit
                )
            accelerator.wait_for_everyone()
    progress.close()

    # Save the model folder.
    state["step"] = step
    state["wall_seconds"] = wall_before + time.perf_counter() - wall_start
    state["tokens_per_second"] = state["tokens_seen"] / max(state["train_seconds"], 1e-9)
    if main:
        data = {**identity, "train_examples": len(examples), "too_long": too_long, "eval_examples": len(eval_examples)}
        run = {"steps": step, "epochs": step / steps_per_epoch, **{k: v for k, v in state.items() if k != "step"}}
        run |= {"processes": world, "device": str(accelerator.device), "precision": precision}
        _save_model(out, accelerator.unwrap_model(model, keep_fp32_wrapper=False), tokenizer, config, data, run)
    accelerator.wait_for_everyone()
    return TrainResult(
        output_dir=out,
        steps=step,
        tokens_seen=state["tokens_seen"],
        train_seconds=state["train_seconds"],
        tokens_per_second=state["tokens_per_second"],
        train_loss=state["train_loss"],
        eval_loss=state["eval_loss"],
        examples=len(examples),
        too_long=too_long,
    )


def _save_model(
    out: Path, model: Any, tokenizer: Any, config: TrainConfig, data: dict[str, Any], run: dict[str, Any]
) -> None:
    """Weights (LoRA merged in; the adapter also under ``adapter/``), config, tokenizer, curve, then ``csgpt.json``."""
    trainable = count_parameters(model, trainable=True)
    if config.lora:
        model.save_pretrained(out / "adapter")
        model = model.merge_and_unload()
    model.config.use_cache = True
    model.save_pretrained(out)
    tokenizer.save_pretrained(out)
    _write_curve(out)
    prompt = {
        "format": PROMPT_FORMAT,
        "fingerprint": format_fingerprint(),
        "with_text": config.with_text,
        "bos_token": tokenizer.bos_token,
        "end": "eos",
        "eos_token": tokenizer.eos_token,
        "context_length": config.context_length,
    }
    training = {**run, "parameters": count_parameters(model), "trainable_parameters": trainable}
    write_model_card(out, {"prompt": prompt, "config": config.to_dict(), "data": data, "training": training})


def _truncate_log(path: Path, step: int) -> None:
    """Drop the log lines of steps after ``step`` (a resumed run logs them again)."""
    if path.exists():
        lines = [line for line in path.read_text().splitlines() if line.strip() and json.loads(line)["step"] <= step]
        path.write_text("".join(line + "\n" for line in lines))


def _load_tokenizer(out: Path) -> Any:
    from transformers import AutoTokenizer

    return AutoTokenizer.from_pretrained(out)
