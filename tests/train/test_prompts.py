import pytest

from csgpt.errors import CsgptError
from csgpt.train.prompts import IGNORE_INDEX, encode_example, encode_examples, encode_prompt, prompt_text, target_text

INPUT = "# reuse: S2 S6\nimport openmc\nS1 = openmc.XPlane(x0=0.0)\nC1 = openmc.Cell(region=+S1)\n"
OUTPUT = "S7 = openmc.ZPlane(z0=25.0)\nC2 = openmc.Cell(region=-S7 & +S6)\n"


@pytest.fixture(scope="module")
def tokenizer(rows):
    pytest.importorskip("transformers")
    from csgpt.train.tokenizer import train_tokenizer

    return train_tokenizer([prompt_text(r["input"]) + target_text(r["output"]) for r in rows], 400)


def test_the_text_line_follows_the_reuse_line():
    assert prompt_text(INPUT, "boss on top").splitlines()[:3] == [
        "# reuse: S2 S6",
        "# text: boss on top",
        "import openmc",
    ]
    assert prompt_text(INPUT.removeprefix("# reuse: S2 S6\n"), "boss").startswith("# text: boss\nimport openmc\n")


def test_a_text_line_is_replaced_or_dropped():
    with_text = prompt_text(INPUT, "old words")
    assert prompt_text(with_text, "new words") == prompt_text(INPUT, "new words")
    assert prompt_text(with_text) == prompt_text(with_text, "  ") == INPUT
    assert prompt_text(INPUT.rstrip("\n")) == INPUT  # a prompt always ends with a line break


def test_a_text_must_be_one_line():
    with pytest.raises(CsgptError, match="one line"):
        prompt_text(INPUT, "two\nlines")


def test_a_target_ends_with_one_line_break():
    assert target_text(OUTPUT) == target_text(OUTPUT + "\n\n") == target_text(OUTPUT.rstrip()) == OUTPUT


def test_encode_example_masks_bos_and_prompt(tokenizer):
    e = encode_example(tokenizer, {"input": INPUT, "output": OUTPUT, "text": ""}, True, 1024)
    prompt = encode_prompt(tokenizer, INPUT)
    assert e.input_ids[: e.prompt_length] == tuple(prompt) and prompt[0] == tokenizer.bos_token_id
    assert e.labels[: e.prompt_length] == (IGNORE_INDEX,) * e.prompt_length
    assert e.labels[e.prompt_length :] == e.input_ids[e.prompt_length :]
    assert e.input_ids[-1] == tokenizer.eos_token_id
    assert tokenizer.decode(e.input_ids[e.prompt_length : -1]) == OUTPUT


def test_text_only_when_asked(tokenizer):
    row = {"input": INPUT, "output": OUTPUT, "text": "boss on top"}
    with_text = encode_example(tokenizer, row, True, 1024)
    without = encode_example(tokenizer, row, False, 1024)
    assert "# text: boss on top" in tokenizer.decode(with_text.input_ids)
    assert without == encode_example(tokenizer, {**row, "text": ""}, True, 1024)
    assert without.input_ids[: without.prompt_length] == tuple(encode_prompt(tokenizer, INPUT))


def test_long_pairs_are_left_out_not_cut(tokenizer):
    row = {"input": INPUT, "output": OUTPUT}
    n = len(encode_example(tokenizer, row, True, 1024))
    assert encode_example(tokenizer, row, True, n) is not None and encode_example(tokenizer, row, True, n - 1) is None


def test_batch_encoding_is_row_encoding(tokenizer, rows):
    assert encode_examples(tokenizer, rows, True, 400) == [encode_example(tokenizer, r, True, 400) for r in rows]
