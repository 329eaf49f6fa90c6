import json
import re
import shutil

import pytest

from csgpt.errors import CsgptError
from csgpt.train import MODEL_CARD, PROMPT_FORMAT, read_model_card
from tests.train.conftest import tiny_config

torch = pytest.importorskip("torch")
pytest.importorskip("transformers")
pytest.importorskip("accelerate")

from csgpt.train.loop import evaluate, train  # noqa: E402

STEPS = 12


def weights(folder):
    from safetensors.torch import load_file

    return load_file(str(folder / "model.safetensors"))


def encode(tokenizer, rows):
    from csgpt.train.prompts import encode_examples

    return [e for e in encode_examples(tokenizer, rows, True, 1024) if e is not None]


def mean_loss(model, tokenizer, rows):
    from accelerate import Accelerator

    return evaluate(model, encode(tokenizer, rows), 8, tokenizer.pad_token_id, Accelerator(cpu=True))


@pytest.fixture(scope="module")
def trained(data_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("model")
    config = tiny_config(max_steps=STEPS, save_steps=4, eval_steps=6, save_total_limit=3)
    result = train(data_dir, out, config)
    return out, config, result


def test_training_changes_every_weight_and_lowers_the_loss(trained, rows):
    from accelerate.utils import set_seed
    from transformers import AutoModelForCausalLM, AutoTokenizer

    from csgpt.train.model import build_model

    out, config, result = trained
    tokenizer = AutoTokenizer.from_pretrained(out)
    set_seed(config.seed)
    initial = build_model(config, tokenizer)  # the run's starting point: same seed, same weights
    model = AutoModelForCausalLM.from_pretrained(out)  # the folder alone is enough to load the model
    after = dict(model.named_parameters())
    for name, before in initial.named_parameters():
        assert not torch.equal(before, after[name]), f"{name} did not change"
    assert mean_loss(model, tokenizer, rows[:16]) < 0.8 * mean_loss(initial, tokenizer, rows[:16])
    assert result.steps == STEPS and result.tokens_seen > 0 and result.eval_loss is not None


def test_the_model_folder_describes_its_run(trained, data_dir):
    out, config, result = trained
    for name in ("model.safetensors", "config.json", "tokenizer.json", "tokenizer_config.json", "loss.png"):
        assert (out / name).exists(), name
    card = read_model_card(out)
    assert card["prompt_format"] == PROMPT_FORMAT and card["prompt"]["end"] == "eos"
    assert card["config"] == config.to_dict()
    assert card["data"]["dataset_json_sha256"] and card["data"]["rows"]["train"] == card["data"]["train_examples"]
    training = card["training"]
    assert training["steps"] == STEPS and training["tokens_seen"] == result.tokens_seen
    assert training["eval_loss"] == pytest.approx(result.eval_loss) and training["wall_seconds"] > 0
    log = [json.loads(line) for line in (out / "train_log.jsonl").read_text().splitlines()]
    assert [r["step"] for r in log if "loss" in r] == list(range(1, STEPS + 1))
    assert [r["step"] for r in log if "eval_loss" in r] == [6, 12]
    assert all(r["tokens_per_second"] > 0 for r in log if "loss" in r)
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == ["step-000004", "step-000008", "step-000012"]


def test_resume_continues_at_the_checkpoint_step(trained, data_dir, tmp_path):
    out, config, _ = trained
    copy = tmp_path / "model"
    shutil.copytree(out, copy)
    shutil.rmtree(copy / "checkpoints" / "step-000012")
    (copy / MODEL_CARD).unlink()  # as if the run had stopped after step 9
    result = train(data_dir, copy, config, resume=True)
    assert result.steps == STEPS
    card = read_model_card(copy)
    assert card["training"]["resumed_from"] == [8]
    log = [json.loads(line) for line in (copy / "train_log.jsonl").read_text().splitlines()]
    assert [r["step"] for r in log if "loss" in r] == list(range(1, STEPS + 1))  # steps 9-12 once, from the resumed run
    resumed, uninterrupted = weights(copy), weights(out)
    for name, value in uninterrupted.items():
        assert torch.allclose(resumed[name], value, atol=1e-6), name


def test_a_run_is_not_overwritten_nor_resumed_from_nothing(trained, data_dir, tmp_path):
    out, config, _ = trained
    with pytest.raises(CsgptError, match="already holds a training run"):
        train(data_dir, out, config)
    with pytest.raises(CsgptError, match="no checkpoint to resume"):
        train(data_dir, tmp_path / "empty", config, resume=True)
    with pytest.raises(CsgptError, match="differ from the run's: --num-layers, --lr;"):
        train(data_dir, out, tiny_config(lr=1e-3, num_layers=3), resume=True)


def test_too_short_a_context(data_dir, tmp_path):
    with pytest.raises(CsgptError, match="no train pair fits --context-length 20"):
        train(data_dir, tmp_path / "m", tiny_config(context_length=20, max_steps=1))


def test_missing_data(tmp_path):
    with pytest.raises(CsgptError, match="no train-\\*.parquet shards"):
        train(tmp_path, tmp_path / "m", tiny_config(max_steps=1))


def test_right_padding_needs_no_attention_mask(rows):
    from transformers import LlamaConfig, LlamaForCausalLM

    from csgpt.train.data import collate
    from csgpt.train.loop import _forward
    from csgpt.train.model import build_tokenizer

    config = tiny_config()
    tokenizer = build_tokenizer(config, rows)
    batch = collate(encode(tokenizer, rows[:6]), tokenizer.pad_token_id)
    assert (batch["attention_mask"] == 0).any()
    torch.manual_seed(0)
    model = LlamaForCausalLM(
        LlamaConfig(
            vocab_size=len(tokenizer), hidden_size=32, intermediate_size=64, num_hidden_layers=2, num_attention_heads=2
        )
    )
    assert torch.allclose(_forward(model, batch), model(**batch).loss, atol=1e-6)


def test_a_text_model_trains_with_the_word_pretokenizer(data_dir, tmp_path):
    from transformers import AutoTokenizer

    out = tmp_path / "words"
    train(data_dir, out, tiny_config(max_steps=2, save_steps=2, eval_steps=2, with_text=True, pretokenizer="words"))
    assert read_model_card(out)["config"]["pretokenizer"] == "words"
    tokenizer = AutoTokenizer.from_pretrained(out)
    line = "# text: a round boss on the top face\n"
    pieces = [tokenizer.decode([i]) for i in tokenizer(line, add_special_tokens=False)["input_ids"]]
    assert "".join(pieces) == line
    assert not [p for p in pieces if re.search(r"[A-Za-z] +[A-Za-z]", p)], pieces  # no piece spans two words
