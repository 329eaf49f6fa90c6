"""The model and tokenizer a run trains: built from the config, or a pretrained model with optional LoRA."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from csgpt.errors import CsgptError
from csgpt.train.presets import TrainConfig
from csgpt.train.prompts import prompt_text, target_text
from csgpt.train.tokenizer import train_tokenizer

__all__ = ["TOKENIZER_ROWS", "build_model", "build_tokenizer", "count_parameters"]

# The tokenizer learns from this many train rows at most, spread evenly over the split: the
# scripts' pieces are few, and their frequencies settle long before (MFCAD: 42,000 rows, 32 s).
TOKENIZER_ROWS = 20_000


def build_tokenizer(config: TrainConfig, train_rows: Sequence[dict[str, Any]]) -> Any:
    """The base model's tokenizer, or one trained on the train split's prompts and targets (see TOKENIZER_ROWS).

    Raises:
        CsgptError: the base model's tokenizer cannot be loaded.
    """
    if config.base_model is not None:
        from transformers import AutoTokenizer

        try:
            tokenizer = AutoTokenizer.from_pretrained(config.base_model)
        except (OSError, ValueError) as e:
            raise CsgptError(
                f"cannot load a tokenizer from --base-model {config.base_model!r} ({e}); give a folder written by "
                "save_pretrained, or a hub id on a machine that can reach the hub"
            ) from e
        if tokenizer.eos_token_id is None:
            raise CsgptError(f"the tokenizer of {config.base_model} has no eos token, which ends every target")
        if tokenizer.pad_token_id is None:
            tokenizer.pad_token = tokenizer.eos_token
        tokenizer.model_max_length = config.context_length
        return tokenizer

    def texts() -> Any:
        for row in train_rows[:: max(1, len(train_rows) // TOKENIZER_ROWS)]:
            yield prompt_text(row["input"], row.get("text") if config.with_text else None)
            yield target_text(row["output"])

    assert config.vocab_size is not None and config.pretokenizer is not None
    return train_tokenizer(texts(), config.vocab_size, config.pretokenizer, config.context_length)


def build_model(config: TrainConfig, tokenizer: Any, dtype: Any = "auto") -> Any:
    """A causal LM: Llama-style from the config, or ``config.base_model`` from_pretrained, with LoRA if asked.

    The caller seeds torch first; the same seed gives the same initial weights. ``dtype`` is the
    dtype a base model's weights load in (``"auto"``: its checkpoint's); a model built from the
    config is fp32.

    Raises:
        CsgptError: the base model cannot be loaded, or LoRA's target modules are not in it.
    """
    if config.base_model is None:
        from transformers import LlamaConfig, LlamaForCausalLM

        hidden, intermediate, layers, heads = (
            config.hidden_size,
            config.intermediate_size,
            config.num_layers,
            config.num_heads,
        )
        # TrainConfig.check() refuses a model built from scratch without them.
        assert hidden is not None and intermediate is not None and layers is not None and heads is not None
        llama = LlamaConfig(
            vocab_size=len(tokenizer),
            hidden_size=hidden,
            intermediate_size=intermediate,
            num_hidden_layers=layers,
            num_attention_heads=heads,
            num_key_value_heads=config.num_kv_heads,
            max_position_embeddings=config.context_length,
            tie_word_embeddings=True,
            bos_token_id=tokenizer.bos_token_id,
            eos_token_id=tokenizer.eos_token_id,
            pad_token_id=tokenizer.pad_token_id,
        )
        model: Any = LlamaForCausalLM(llama)
    else:
        from transformers import AutoModelForCausalLM

        try:
            model = AutoModelForCausalLM.from_pretrained(config.base_model, dtype=dtype)
        except (OSError, ValueError) as e:
            raise CsgptError(
                f"cannot load --base-model {config.base_model!r} ({e}); give a folder written by save_pretrained, "
                "or a hub id on a machine that can reach the hub"
            ) from e
        # A longer --context-length than the base model was made for: its rotary positions reach on, and the
        # config says so (what the card, and the model's next user, read).
        if getattr(model.config, "max_position_embeddings", config.context_length) < config.context_length:
            model.config.max_position_embeddings = config.context_length
    if config.gradient_checkpointing:
        model.gradient_checkpointing_enable()
        model.config.use_cache = False
    if config.lora:
        from peft import LoraConfig, get_peft_model

        targets = [t.strip() for t in config.lora_targets.split(",") if t.strip()]
        names = {name.rsplit(".", 1)[-1] for name, _ in model.named_modules()}
        missing = [t for t in targets if t not in names]
        if missing:
            raise CsgptError(f"--lora-targets {', '.join(missing)} are not modules of {config.base_model}")
        lora = LoraConfig(
            task_type="CAUSAL_LM",
            r=config.lora_r,
            lora_alpha=config.lora_alpha,
            lora_dropout=config.lora_dropout,
            target_modules=targets,
        )
        model = get_peft_model(model, lora)
    return model


def count_parameters(model: Any, trainable: bool = False) -> int:
    return sum(p.numel() for p in model.parameters() if p.requires_grad or not trainable)
