"""Training configurations: one dataclass, every field a command-line flag, and named presets.

``tiny`` and ``small`` are Llama-style models built from the config with a tokenizer trained on
the corpus, sized to train on a 2-core CPU in about an hour (``bench/train_speed.py`` measures
them); ``deepseek-coder-1.3b`` fine-tunes the paper's model (``--base-model`` a local folder or a
hub id) on one or several GPUs, fully or with ``--lora``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

from csgpt.errors import CsgptError
from csgpt.train.tokenizer import PRETOKENIZERS

__all__ = ["ARCHITECTURE_FIELDS", "PRESETS", "TrainConfig", "preset"]

MIXED_PRECISION = ("auto", "no", "bf16", "fp16")
ARCHITECTURE_FIELDS = (
    "hidden_size",
    "intermediate_size",
    "num_layers",
    "num_heads",
    "num_kv_heads",
    "vocab_size",
    "pretokenizer",
)
# Fields that may differ when a run is resumed: they change how long or how visibly it runs, not what it learns.
RESUMABLE_FIELDS = (
    "max_steps",
    "save_steps",
    "save_total_limit",
    "eval_steps",
    "eval_max_examples",
    "log_steps",
    "threads",
    "progress",
)


def _f(default: Any, help: str, **extra: Any) -> Any:
    return field(default=default, metadata={"help": help, **extra})


@dataclass(frozen=True)
class TrainConfig:
    """Everything a training run depends on; ``csgpt.json`` keeps it beside the weights."""

    preset: str = _f("tiny", "the preset these values started from")
    with_text: bool = _f(True, "put each row's text line in its prompt (--no-text: never)", flag="text")
    # The model.
    base_model: str | None = _f(None, "fine-tune this model (a local folder or a hub id) instead of building one")
    hidden_size: int | None = _f(128, "width of the model built from scratch")
    intermediate_size: int | None = _f(384, "width of its MLP")
    num_layers: int | None = _f(4, "its transformer layers")
    num_heads: int | None = _f(4, "its attention heads")
    num_kv_heads: int | None = _f(4, "its key/value heads (fewer than heads: grouped-query attention)")
    vocab_size: int | None = _f(2000, "most tokens of the tokenizer trained on the corpus")
    pretokenizer: str | None = _f("lines", f"pieces BPE may merge within: {' or '.join(PRETOKENIZERS)}")
    context_length: int = _f(1024, "most tokens per example; longer pairs are left out")
    lora: bool = _f(False, "train LoRA adapters (peft) instead of every weight; merged into the saved model")
    lora_r: int = _f(16, "LoRA rank")
    lora_alpha: int = _f(32, "LoRA alpha")
    lora_dropout: float = _f(0.05, "LoRA dropout")
    lora_targets: str = _f("q_proj,k_proj,v_proj,o_proj,gate_proj,up_proj,down_proj", "modules LoRA adapts")
    # The optimisation.
    batch_size: int = _f(8, "examples per micro-batch and process")
    grad_accum: int = _f(1, "micro-batches per optimizer step")
    lr: float = _f(2e-3, "peak learning rate (AdamW)")
    min_lr_ratio: float = _f(0.1, "final learning rate as a share of the peak (cosine decay)")
    warmup_steps: int = _f(100, "steps of linear warm-up")
    weight_decay: float = _f(0.1, "AdamW weight decay")
    adam_beta1: float = _f(0.9, "AdamW's first beta (decay of the gradient's running mean)")
    adam_beta2: float = _f(0.95, "AdamW's second beta (decay of the squared gradient's running mean)")
    adam_eps: float = _f(1e-8, "AdamW's epsilon (added to the root of the squared mean)")
    max_grad_norm: float = _f(1.0, "gradient clipping norm")
    epochs: float = _f(1.0, "passes over the train split, when max_steps is 0")
    max_steps: int = _f(6000, "optimizer steps (0: as many as epochs make)")
    seed: int = _f(0, "seed of initialisation and data order")
    mixed_precision: str = _f("auto", "no, bf16 or fp16; auto is bf16 on a GPU that has it and fp32 on CPU")
    gradient_checkpointing: bool = _f(False, "recompute activations in the backward pass (less GPU memory)")
    # Bookkeeping.
    eval_steps: int = _f(500, "steps between evaluations on the test split (and one at the end)")
    eval_max_examples: int = _f(512, "most test examples an evaluation reads (0: all)")
    save_steps: int = _f(500, "steps between checkpoints (and one at the end)")
    save_total_limit: int = _f(2, "checkpoints kept (the newest)")
    log_steps: int = _f(10, "steps between lines of train_log.jsonl")
    threads: int = _f(2, "CPU threads for torch")
    progress: bool = _f(True, "show a progress bar")

    def check(self) -> None:
        """Raise once for every problem at the same time.

        Raises:
            CsgptError: the values that cannot work together, each with the flag that sets it.
        """
        problems = []
        if self.base_model is None:
            missing = [f"--{n.replace('_', '-')}" for n in ARCHITECTURE_FIELDS if getattr(self, n) is None]
            if missing:
                problems.append(f"a model built from scratch needs {', '.join(missing)} (or --base-model)")
            elif self.hidden_size % self.num_heads or self.num_heads % self.num_kv_heads:  # type: ignore[operator]
                problems.append("--hidden-size must be a multiple of --num-heads, and that of --num-kv-heads")
            if self.pretokenizer is not None and self.pretokenizer not in PRETOKENIZERS:
                problems.append(f"--pretokenizer must be one of {', '.join(PRETOKENIZERS)}")
        for name in ("context_length", "batch_size", "grad_accum", "save_steps", "eval_steps", "log_steps", "threads"):
            if getattr(self, name) < 1:
                problems.append(f"--{name.replace('_', '-')} must be at least 1")
        if self.max_steps < 0 or (self.max_steps == 0 and self.epochs <= 0):
            problems.append("give a positive --max-steps, or --max-steps 0 and a positive --epochs")
        if self.lr <= 0:
            problems.append("--lr must be positive")
        if not (0 <= self.adam_beta1 < 1 and 0 <= self.adam_beta2 < 1):
            problems.append("--adam-beta1 and --adam-beta2 must be within 0..1 (1 excluded)")
        if self.adam_eps <= 0:
            problems.append("--adam-eps must be positive")
        if not 0 <= self.min_lr_ratio <= 1:
            problems.append("--min-lr-ratio must be within 0..1")
        if self.mixed_precision not in MIXED_PRECISION:
            problems.append(f"--mixed-precision must be one of {', '.join(MIXED_PRECISION)}")
        if self.lora and (self.lora_r < 1 or not self.lora_targets.strip()):
            problems.append("--lora needs --lora-r of at least 1 and some --lora-targets")
        if self.lora and self.base_model is None:
            problems.append("--lora adapts a pretrained model: give --base-model too")
        if problems:
            raise CsgptError("train: " + "; ".join(problems))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> TrainConfig:
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in values.items() if k in known})


_FROM_BASE: dict[str, Any] = dict.fromkeys(ARCHITECTURE_FIELDS)

PRESETS: dict[str, TrainConfig] = {
    # About 0.9M parameters; 6000 steps of 8 MFCAD pairs (36M tokens) take about 50 minutes on 2 idle cores.
    "tiny": TrainConfig(),
    # About 4.8M parameters; 2000 steps of 8 MFCAD pairs (12M tokens) take about 55 minutes on 2 idle cores.
    "small": TrainConfig(
        preset="small",
        hidden_size=256,
        intermediate_size=768,
        num_layers=6,
        num_heads=8,
        num_kv_heads=4,
        lr=1e-3,
        max_steps=2000,
    ),
    # The paper's model: full fine-tuning by default (fp32 weights and AdamW state, about 21 GB, bf16 autocast),
    # --lora for less memory.
    "deepseek-coder-1.3b": TrainConfig(
        preset="deepseek-coder-1.3b",
        base_model="deepseek-ai/deepseek-coder-1.3b-base",
        **_FROM_BASE,
        context_length=2048,
        lr=2e-5,
        min_lr_ratio=0.0,
        warmup_steps=100,
        weight_decay=0.0,
        epochs=1.0,
        max_steps=0,
        batch_size=8,
        grad_accum=4,
        eval_steps=1000,
        save_steps=1000,
        log_steps=20,
        threads=8,
    ),
}


def preset(name: str, **overrides: Any) -> TrainConfig:
    """A preset with some fields replaced (the command line's flags).

    Raises:
        CsgptError: an unknown preset or field name.
    """
    if name not in PRESETS:
        raise CsgptError(f"unknown preset {name!r}; choose one of {', '.join(PRESETS)}")
    known = {f.name for f in fields(TrainConfig)}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise CsgptError(f"unknown training settings: {', '.join(unknown)}")
    config = replace(PRESETS[name], **overrides)
    if config.base_model is not None:
        clash = [f"--{n.replace('_', '-')}" for n in ARCHITECTURE_FIELDS if overrides.get(n) is not None]
        if clash:
            raise CsgptError(
                f"train: {', '.join(clash)} cannot change a --base-model; its own config and tokenizer decide"
            )
        config = replace(config, **_FROM_BASE)
    return config
