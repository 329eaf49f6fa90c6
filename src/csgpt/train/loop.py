"""A training run, top to bottom: setup, data, model, fit (evaluating and checkpointing), finish.

:func:`train` reads as those steps: :func:`_start` decides whether the run is fresh or resumed,
:func:`_setup` makes the accelerator, :func:`_load_data` the tokenizer and the encoded splits,
:func:`_build` the model, optimizer and schedule, :func:`_restore` the checkpoint's
:class:`LoopState`, :func:`_fit` the loop (one :func:`_optimizer_step` at a time, then
:func:`_after_step` logs, evaluates and saves), and :func:`_finish` the model folder.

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
from collections.abc import Callable, Sequence
from contextlib import nullcontext
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from csgpt.errors import CsgptError
from csgpt.train.checkpoint import latest_checkpoint, load_checkpoint, save_checkpoint
from csgpt.train.data import collate, data_identity, epoch_batches, read_split
from csgpt.train.model import build_model, build_tokenizer, count_parameters
from csgpt.train.model_card import MODEL_CARD, read_model_card, write_model_card
from csgpt.train.presets import ARCHITECTURE_FIELDS, RESUMABLE_FIELDS, TrainConfig
from csgpt.train.progress import LOG, Progress, truncate_log, write_curve
from csgpt.train.prompts import IGNORE_INDEX, PROMPT_FORMAT, Example, encode_examples, format_fingerprint

__all__ = ["LOG", "LoopState", "TrainResult", "evaluate", "train"]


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


@dataclass
class LoopState:
    """How far a run has got: what a checkpoint's ``state.json`` keeps besides the config and the data."""

    step: int = 0
    tokens_seen: int = 0
    target_tokens_seen: int = 0
    train_seconds: float = 0.0
    wall_seconds: float = 0.0
    resumed_from: list[int] = field(default_factory=list)  # the steps a run was resumed at
    eval_loss: float | None = None
    train_loss: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, saved: dict[str, Any]) -> LoopState:
        """The state of a ``state.json`` (its config and data are the caller's to read)."""
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in saved.items() if k in known})


@dataclass(frozen=True)
class _Data:
    """The tokenizer, the encoded splits, and how the train split makes optimizer steps."""

    tokenizer: Any
    examples: list[Example]
    eval_examples: list[Example]
    too_long: int  # train pairs left out: longer than the context
    lengths: list[int]
    per_step: int  # batches per optimizer step, all processes together
    steps_per_epoch: int
    total: int  # the run's optimizer steps


@dataclass(frozen=True)
class _Run:
    """What the loop works with, fixed for the whole run."""

    out: Path
    config: TrainConfig
    identity: dict[str, Any]
    accelerator: Any
    precision: str
    data: _Data
    model: Any
    optimizer: Any
    scheduler: Any
    wall_start: float  # time.perf_counter() when this process started the run
    wall_before: float  # wall seconds of the runs before a resume

    def wall_seconds(self) -> float:
        return self.wall_before + time.perf_counter() - self.wall_start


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
    accelerator, precision = _setup(config)
    wall_start = time.perf_counter()
    data = _load_data(data_dir, out, config, accelerator, fresh=checkpoint is None)
    model, optimizer, scheduler = _build(config, data, precision, accelerator)
    state = _restore(checkpoint, out, model, optimizer, scheduler, accelerator)
    run = _Run(
        out, config, identity, accelerator, precision, data, model, optimizer, scheduler, wall_start, state.wall_seconds
    )
    _fit(run, state)
    return _finish(run, state)


# Setup: the run's config and checkpoint, the accelerator.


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


def _setup(config: TrainConfig) -> tuple[Any, str]:
    """The accelerator and the mixed precision it runs."""
    import torch
    from accelerate import Accelerator

    torch.set_num_threads(config.threads)
    precision = _precision(config)
    # cpu=True where there is no accelerator: then several processes (torchrun) train with gloo.
    return Accelerator(mixed_precision=precision, cpu=not torch.accelerator.is_available()), precision


def _precision(config: TrainConfig) -> str:
    if config.mixed_precision != "auto":
        return config.mixed_precision
    import torch

    return "bf16" if torch.cuda.is_available() and torch.cuda.is_bf16_supported() else "no"


# Data: the tokenizer (the main process trains it, every process loads it) and the encoded splits.


def _load_data(data_dir: str | Path, out: Path, config: TrainConfig, accelerator: Any, fresh: bool) -> _Data:
    """The tokenizer (trained on the train split in a fresh run) and the splits it encodes.

    Raises:
        CsgptError: no train pair fits the context, or too few make one optimizer step.
    """
    train_rows, test_rows = read_split(data_dir, "train"), read_split(data_dir, "test")
    if accelerator.is_main_process and fresh:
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
    eval_examples = _encode(tokenizer, _eval_rows(test_rows, config), config)[0]
    lengths = [len(e) for e in examples]
    world = accelerator.num_processes
    per_step = world * config.grad_accum
    steps_per_epoch = len(epoch_batches(lengths, config.batch_size, config.seed, 0)) // per_step
    if steps_per_epoch < 1:
        raise CsgptError(
            f"{len(examples)} examples make fewer batches than one step needs ({world} processes x "
            f"--grad-accum {config.grad_accum}); lower --batch-size or --grad-accum"
        )
    total = config.max_steps or math.ceil(config.epochs * steps_per_epoch)
    return _Data(tokenizer, examples, eval_examples, too_long, lengths, per_step, steps_per_epoch, total)


def _load_tokenizer(out: Path) -> Any:
    from transformers import AutoTokenizer

    return AutoTokenizer.from_pretrained(out)


def _eval_rows(rows: list[dict[str, Any]], config: TrainConfig) -> list[dict[str, Any]]:
    """The test rows an evaluation reads: at most ``eval_max_examples``, picked by the seed, in their order."""
    if config.eval_max_examples and len(rows) > config.eval_max_examples:
        picked = np.random.default_rng(config.seed).choice(len(rows), config.eval_max_examples, replace=False)
        return [rows[i] for i in sorted(picked)]
    return rows


def _encode(tokenizer: Any, rows: list[dict[str, Any]], config: TrainConfig) -> tuple[list[Example], int, int]:
    """The examples that fit the context, how many did not, and the shortest length."""
    encoded = [e for e in encode_examples(tokenizer, rows, config.with_text, 1 << 30) if e is not None]
    fit = [e for e in encoded if len(e) <= config.context_length]
    return fit, len(encoded) - len(fit), min((len(e) for e in encoded), default=0)


# The model, the optimizer and its schedule, and the checkpoint's state.


def _build(config: TrainConfig, data: _Data, precision: str, accelerator: Any) -> tuple[Any, Any, Any]:
    """The model (seeded), AdamW and the learning-rate schedule; model and optimizer prepared by accelerate."""
    import torch
    from accelerate.utils import set_seed

    set_seed(config.seed)
    # Full fine-tuning keeps fp32 master weights; LoRA under bf16 freezes the base in bf16.
    dtype = torch.bfloat16 if config.lora and precision == "bf16" else torch.float32
    model = build_model(config, data.tokenizer, dtype)
    optimizer = _optimizer(model, config)
    scheduler = torch.optim.lr_scheduler.LambdaLR(optimizer, _schedule(config, data.total))
    model, optimizer = accelerator.prepare(model, optimizer)
    return model, optimizer, scheduler


def _optimizer(model: Any, config: TrainConfig) -> Any:
    """AdamW over the trainable weights; biases and norms (fewer than two dimensions) without weight decay."""
    import torch

    trainable = [p for p in model.parameters() if p.requires_grad]
    groups = [
        {"params": [p for p in trainable if p.ndim >= 2], "weight_decay": config.weight_decay},
        {"params": [p for p in trainable if p.ndim < 2], "weight_decay": 0.0},
    ]
    betas = (config.adam_beta1, config.adam_beta2)
    return torch.optim.AdamW(groups, lr=config.lr, betas=betas, eps=config.adam_eps, fused=True)


def _schedule(config: TrainConfig, total: int) -> Callable[[int], float]:
    """The learning rate's factor at a step: linear warm-up, then cosine decay to ``min_lr_ratio``."""

    def factor(step: int) -> float:
        if step < config.warmup_steps:
            return (step + 1) / (config.warmup_steps + 1)
        progress = min(1.0, (step - config.warmup_steps) / max(1, total - config.warmup_steps))
        return config.min_lr_ratio + (1 - config.min_lr_ratio) * 0.5 * (1 + math.cos(math.pi * progress))

    return factor


def _restore(
    checkpoint: Path | None, out: Path, model: Any, optimizer: Any, scheduler: Any, accelerator: Any
) -> LoopState:
    """A fresh state, or the checkpoint's: its weights, optimizer, schedule and random state restored, and the
    log lines of later steps dropped."""
    if checkpoint is None:
        return LoopState()
    state = LoopState.from_dict(load_checkpoint(checkpoint, accelerator.unwrap_model(model), optimizer, scheduler))
    state.resumed_from = [*state.resumed_from, state.step]
    if accelerator.is_main_process:
        truncate_log(out / LOG, state.step)
    return state


# Fit: step k takes batches k*per_step .. (k+1)*per_step of its epoch, process r every world-th of them.


def _fit(run: _Run, state: LoopState) -> None:
    """Train from ``state.step`` to the last step, logging, evaluating and checkpointing on the way."""
    config, data = run.config, run.data
    progress = Progress(run.out, state.step, data.total, run.accelerator, config.progress)
    batches: list[list[int]] = []
    batches_epoch = -1
    run.model.train()
    while state.step < data.total:
        epoch, offset = divmod(state.step, data.steps_per_epoch)
        if epoch != batches_epoch:
            batches, batches_epoch = epoch_batches(data.lengths, config.batch_size, config.seed, epoch), epoch
        started = time.perf_counter()
        step_batches = batches[offset * data.per_step : (offset + 1) * data.per_step]
        loss = _optimizer_step(run, step_batches)
        seconds = time.perf_counter() - started
        tokens = sum(data.lengths[i] for ids in step_batches for i in ids)
        state.step += 1
        state.tokens_seen += tokens
        state.target_tokens_seen += sum(
            len(data.examples[i]) - data.examples[i].prompt_length for b in step_batches for i in b
        )
        state.train_seconds += seconds
        progress.step(loss, tokens, seconds)
        _after_step(run, state, progress)
    progress.close()


def _optimizer_step(run: _Run, step_batches: list[list[int]]) -> Any:
    """One optimizer step over this process's share of a step's batches; returns its loss (a device tensor)."""
    import torch

    accelerator, config, model = run.accelerator, run.config, run.model
    rank, world = accelerator.process_index, accelerator.num_processes
    step_loss = torch.zeros((), device=accelerator.device)
    for micro in range(config.grad_accum):
        ids = step_batches[micro * world + rank]
        batch = _batch(run.data.examples, ids, run.data.tokenizer.pad_token_id, accelerator.device)
        with nullcontext() if micro == config.grad_accum - 1 else accelerator.no_sync(model):
            loss = _forward(model, batch)
            accelerator.backward(loss / config.grad_accum)
        step_loss += loss.detach() / config.grad_accum
    if config.max_grad_norm > 0:
        accelerator.clip_grad_norm_(model.parameters(), config.max_grad_norm)
    run.optimizer.step()
    run.scheduler.step()
    run.optimizer.zero_grad(set_to_none=True)
    return step_loss


def _after_step(run: _Run, state: LoopState, progress: Progress) -> None:
    """The log line, the evaluation and the checkpoint that fall on this step (all of them on the last)."""
    config, step = run.config, state.step
    last = step == run.data.total
    if step % config.log_steps == 0 or last:
        state.train_loss = progress.line(step, float(run.scheduler.get_last_lr()[0]), state.tokens_seen)
    if step % config.eval_steps == 0 or last:
        pad_id = run.data.tokenizer.pad_token_id
        state.eval_loss = evaluate(run.model, run.data.eval_examples, config.batch_size, pad_id, run.accelerator)
        if state.eval_loss is not None:
            progress.write({"step": step, "eval_loss": state.eval_loss})
    if step % config.save_steps == 0 or last:
        state.wall_seconds = run.wall_seconds()
        if run.accelerator.is_main_process:
            saved = {**state.to_dict(), "config": config.to_dict(), "data": run.identity}
            model = run.accelerator.unwrap_model(run.model)
            save_checkpoint(run.out, model, run.optimizer, run.scheduler, saved, config.save_total_limit)
        run.accelerator.wait_for_everyone()


def _batch(examples: Sequence[Example], ids: Sequence[int], pad_id: int, device: Any) -> dict[str, Any]:
    return {k: v.to(device) for k, v in collate([examples[i] for i in ids], pad_id).items()}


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
            batch = _batch(examples, ids, pad_id, accelerator.device)
            loss = _forward(inner, batch)
            n = (batch["labels"] != IGNORE_INDEX).sum()
            total += torch.stack([loss.double() * n, n.double()])
    inner.train(was_training)
    total = accelerator.reduce(total, reduction="sum")
    return float(total[0] / total[1]) if total[1] > 0 else None


# Finish: the model folder.


def _finish(run: _Run, state: LoopState) -> TrainResult:
    """Write the model folder (main process) and say what the run did."""
    accelerator, data = run.accelerator, run.data
    state.wall_seconds = run.wall_seconds()
    tokens_per_second = state.tokens_seen / max(state.train_seconds, 1e-9)
    if accelerator.is_main_process:
        counts = {
            "train_examples": len(data.examples),
            "too_long": data.too_long,
            "eval_examples": len(data.eval_examples),
        }
        progress = {k: v for k, v in state.to_dict().items() if k != "step"}
        training = {"steps": state.step, "epochs": state.step / data.steps_per_epoch, **progress}
        training |= {"tokens_per_second": tokens_per_second, "processes": accelerator.num_processes}
        training |= {"device": str(accelerator.device), "precision": run.precision}
        model = accelerator.unwrap_model(run.model, keep_fp32_wrapper=False)
        _save_model(run.out, model, data.tokenizer, run.config, {**run.identity, **counts}, training)
    accelerator.wait_for_everyone()
    return TrainResult(
        output_dir=run.out,
        steps=state.step,
        tokens_seen=state.tokens_seen,
        train_seconds=state.train_seconds,
        tokens_per_second=tokens_per_second,
        train_loss=state.train_loss,
        eval_loss=state.eval_loss,
        examples=len(data.examples),
        too_long=data.too_long,
    )


def _save_model(
    out: Path, model: Any, tokenizer: Any, config: TrainConfig, data: dict[str, Any], training: dict[str, Any]
) -> None:
    """Weights (LoRA merged in; the adapter also under ``adapter/``), config, tokenizer, curve, then ``csgpt.json``."""
    trainable = count_parameters(model, trainable=True)
    if config.lora:
        model.save_pretrained(out / "adapter")
        model = model.merge_and_unload()
    model.config.use_cache = True
    model.save_pretrained(out)
    tokenizer.save_pretrained(out)
    write_curve(out)
    prompt = {
        "format": PROMPT_FORMAT,
        "fingerprint": format_fingerprint(),
        "with_text": config.with_text,
        "bos_token": tokenizer.bos_token,
        "end": "eos",
        "eos_token": tokenizer.eos_token,
        "context_length": config.context_length,
    }
    training = {**training, "parameters": count_parameters(model), "trainable_parameters": trainable}
    write_model_card(out, {"prompt": prompt, "config": _card_config(config), "data": data, "training": training})


def _card_config(config: TrainConfig) -> dict[str, Any]:
    """The settings as the model card records them.

    A run from a ``--base-model`` leaves the architecture and the tokenizer's pieces to the base,
    so they read None in its settings; when the base is a csgpt model, its card says what they
    are, and the new card says the same (the model and its tokenizer are the base's).
    """
    values = config.to_dict()
    if config.base_model and (Path(config.base_model) / MODEL_CARD).is_file():
        base = read_model_card(config.base_model)["config"]
        for name in ARCHITECTURE_FIELDS:
            if values.get(name) is None:
                values[name] = base.get(name)
    return values
