import argparse
from dataclasses import fields

import pytest

from csgpt.cli.train import add_parser, config_from
from csgpt.errors import CsgptError
from csgpt.train import PRESETS, TrainConfig, preset


def parse(*argv):
    parser = argparse.ArgumentParser()
    add_parser(parser.add_subparsers())
    return parser.parse_args(["train", "data", "-o", "model", *argv])


def test_every_setting_is_a_flag(capsys):
    args = parse("--preset", "small", "--lr", "0.01", "--no-text", "--max-steps", "7", "--pretokenizer", "bytelevel")
    config = config_from(args)
    assert config == preset("small", lr=0.01, with_text=False, max_steps=7, pretokenizer="bytelevel")
    with pytest.raises(SystemExit):
        parse("--help")
    help_text = capsys.readouterr().out
    for f in fields(TrainConfig):
        if f.name != "preset":
            assert "--" + f.metadata.get("flag", f.name).replace("_", "-") in help_text, f.name


def test_flags_not_given_keep_the_preset():
    assert config_from(parse()) == PRESETS["tiny"]
    assert config_from(parse("--preset", "deepseek-coder-1.3b", "--lora")) == preset("deepseek-coder-1.3b", lora=True)


def test_every_problem_at_once():
    with pytest.raises(CsgptError) as e:
        preset("tiny", batch_size=0, lr=-1.0, mixed_precision="fp8", lora=True).check()
    message = str(e.value)
    for part in ("--batch-size must be at least 1", "--lr must be positive", "--mixed-precision", "--base-model too"):
        assert part in message


def test_a_base_model_replaces_the_architecture():
    config = preset("tiny", base_model="some/model")
    assert config.hidden_size is None and config.vocab_size is None
    config.check()
    with pytest.raises(CsgptError, match="unknown preset"):
        preset("huge")
    with pytest.raises(CsgptError, match="unknown training settings: hidden"):
        preset("tiny", hidden=3)


@pytest.mark.parametrize(("name", "low", "high"), [("tiny", 0.5e6, 2e6), ("small", 3e6, 8e6)])
def test_preset_sizes(name, low, high):
    pytest.importorskip("transformers")
    from csgpt.train.model import build_model, count_parameters

    class Vocab:  # a tokenizer as far as building the model goes: the corpus gives about 320 tokens
        bos_token_id, eos_token_id, pad_token_id = 0, 1, 2

        def __len__(self):
            return 320

    assert low < count_parameters(build_model(PRESETS[name], Vocab())) < high


def test_the_word_pretokenizer_is_a_flag():
    config = config_from(parse("--pretokenizer", "words"))
    assert config == preset("tiny", pretokenizer="words")
    config.check()


def test_a_config_saved_before_the_adamw_fields_loads_with_their_defaults():
    saved = {k: v for k, v in PRESETS["tiny"].to_dict().items() if not k.startswith("adam_")}
    config = TrainConfig.from_dict({**saved, "a_field_from_elsewhere": 1})
    assert config == PRESETS["tiny"]
    assert (config.adam_beta1, config.adam_beta2, config.adam_eps) == (0.9, 0.95, 1e-8)
    with pytest.raises(CsgptError, match="--adam-beta1 and --adam-beta2 .*--adam-eps must be positive"):
        preset("tiny", adam_beta2=1.0, adam_eps=0.0).check()
