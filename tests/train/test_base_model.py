"""The pretrained path (deepseek-coder-1.3b) with a tiny Llama saved locally: nothing is downloaded."""

import pytest

from csgpt.errors import CsgptError
from csgpt.train import preset, read_model_card
from csgpt.train.prompts import prompt_text, target_text

torch = pytest.importorskip("torch")
pytest.importorskip("transformers")
pytest.importorskip("peft")

from csgpt.train.loop import train  # noqa: E402


@pytest.fixture(scope="module")
def base_model(rows, tmp_path_factory):
    """A randomly initialised Llama and its tokenizer, written with save_pretrained."""
    from transformers import LlamaConfig, LlamaForCausalLM

    from csgpt.train.tokenizer import train_tokenizer

    folder = tmp_path_factory.mktemp("base")
    tokenizer = train_tokenizer((prompt_text(r["input"]) + target_text(r["output"]) for r in rows), 400)
    torch.manual_seed(0)
    config = LlamaConfig(
        vocab_size=len(tokenizer),
        hidden_size=32,
        intermediate_size=64,
        num_hidden_layers=2,
        num_attention_heads=2,
        num_key_value_heads=1,
        bos_token_id=tokenizer.bos_token_id,
        eos_token_id=tokenizer.eos_token_id,
    )
    LlamaForCausalLM(config).save_pretrained(folder)
    tokenizer.pad_token = None  # as many pretrained tokenizers have it: training pads with eos instead
    tokenizer.save_pretrained(folder)
    return folder


def base_config(base_model, **overrides):
    settings = dict(base_model=str(base_model), batch_size=4, max_steps=4, warmup_steps=0, lr=1e-2, progress=False)
    return preset("deepseek-coder-1.3b", **{**settings, **overrides})


def test_lora_trains_the_adapted_weights_only(base_model, data_dir, tmp_path):
    from safetensors.torch import load_file

    out = tmp_path / "model"
    config = base_config(base_model, lora=True, lora_targets="q_proj,v_proj", threads=1)
    result = train(data_dir, out, config)
    before, after = load_file(str(base_model / "model.safetensors")), load_file(str(out / "model.safetensors"))
    assert set(after) == set(before)  # the adapter is merged: a plain Llama folder, no peft needed to load it
    changed = {name for name in before if not torch.equal(before[name], after[name])}
    assert changed == {n for n in before if n.endswith(("q_proj.weight", "v_proj.weight"))}
    assert (out / "adapter" / "adapter_config.json").exists()
    card = read_model_card(out)
    assert card["config"]["base_model"] == str(base_model) and card["config"]["hidden_size"] is None
    assert card["training"]["trainable_parameters"] < card["training"]["parameters"] / 4
    assert card["prompt"]["eos_token"] == "<|eos|>" and result.steps == 4


def test_full_fine_tuning(base_model, data_dir, tmp_path):
    from safetensors.torch import load_file
    from transformers import AutoModelForCausalLM

    out = tmp_path / "model"
    train(data_dir, out, base_config(base_model, max_steps=2))
    before, after = load_file(str(base_model / "model.safetensors")), load_file(str(out / "model.safetensors"))
    assert all(not torch.equal(before[n], after[n]) for n in before)
    assert AutoModelForCausalLM.from_pretrained(out).config.num_key_value_heads == 1


def test_architecture_flags_cannot_change_a_base_model(base_model):
    with pytest.raises(CsgptError, match="--hidden-size, --num-layers cannot change a --base-model"):
        base_config(base_model, hidden_size=64, num_layers=3)


def test_a_missing_base_model(tmp_path, data_dir):
    with pytest.raises(CsgptError, match="cannot load a tokenizer from --base-model"):
        train(data_dir, tmp_path / "m", base_config(tmp_path / "nothing-here"))


def test_lora_targets_must_exist(base_model, data_dir, tmp_path):
    with pytest.raises(CsgptError, match="--lora-targets c_attn"):
        train(data_dir, tmp_path / "m", base_config(base_model, lora=True, lora_targets="c_attn"))


def test_a_longer_context_than_the_base_models_is_written_in_its_config(base_model, data_dir, tmp_path):
    from transformers import AutoConfig, AutoTokenizer

    assert AutoConfig.from_pretrained(base_model).max_position_embeddings == 2048
    out = tmp_path / "model"
    train(data_dir, out, base_config(base_model, max_steps=1, context_length=4096))
    assert AutoConfig.from_pretrained(out).max_position_embeddings == 4096  # what the next user reads
    assert AutoTokenizer.from_pretrained(out).model_max_length == 4096
    assert read_model_card(out)["prompt"]["context_length"] == 4096


def test_a_model_trained_further_from_a_csgpt_model_records_its_architecture(base_model, data_dir, tmp_path):
    """Its flags leave architecture and tokenizer to the base; its card still says what they are."""
    first = tmp_path / "first"
    train(
        data_dir,
        first,
        preset("tiny", batch_size=4, max_steps=1, hidden_size=32, num_heads=2, num_kv_heads=2, progress=False),
    )
    further = tmp_path / "further"
    train(data_dir, further, preset("tiny", base_model=str(first), batch_size=4, max_steps=1, progress=False))
    before, after = read_model_card(first)["config"], read_model_card(further)["config"]
    assert after["base_model"] == str(first)
    assert after["pretokenizer"] == before["pretokenizer"] == "lines" and after["hidden_size"] == 32
    # a base that is no csgpt model (no card) leaves them unknown
    other = tmp_path / "other"
    train(data_dir, other, base_config(base_model, max_steps=1))
    assert read_model_card(other)["config"]["hidden_size"] is None
