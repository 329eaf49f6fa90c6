import pytest

from csgpt.errors import CsgptError
from csgpt.train.prompts import prompt_text, target_text

pytest.importorskip("transformers")

from csgpt.train.tokenizer import PRETOKENIZERS, train_tokenizer  # noqa: E402


def texts(rows):
    for r in rows:
        yield prompt_text(r["input"])
        yield target_text(r["output"])


@pytest.fixture(scope="module", params=PRETOKENIZERS)
def tokenizer(request, rows):
    return train_tokenizer(texts(rows), 600, request.param)


def ids(tokenizer, text):
    return tokenizer(text, add_special_tokens=False)["input_ids"]


def test_round_trip(tokenizer, rows):
    for text in [*texts(rows[:20]), "# text: hollow Ø12 boss, 45° chamfer\nS1 = openmc.XPlane(x0=-0.000001)\n"]:
        assert tokenizer.decode(ids(tokenizer, text)) == text


def test_every_digit_is_a_token(tokenizer):
    merged = [t for t in tokenizer.get_vocab() if any(c.isdigit() for c in t) and len(t) > 1]
    assert merged == []
    assert tokenizer.convert_ids_to_tokens(ids(tokenizer, "x0=40.25"))[-5:] == ["4", "0", ".", "2", "5"]


def test_a_prompt_ends_on_a_token_boundary(tokenizer, rows):
    for r in rows:
        prompt, target = prompt_text(r["input"]), target_text(r["output"])
        assert ids(tokenizer, prompt + target) == ids(tokenizer, prompt) + ids(tokenizer, target)


def test_special_tokens_survive_saving(tokenizer, tmp_path):
    from transformers import AutoTokenizer

    tokenizer.save_pretrained(tmp_path)
    loaded = AutoTokenizer.from_pretrained(tmp_path)
    assert (loaded.bos_token, loaded.eos_token, loaded.pad_token) == ("<|bos|>", "<|eos|>", "<|pad|>")
    assert len({loaded.bos_token_id, loaded.eos_token_id, loaded.pad_token_id}) == 3
    text = "C3 = openmc.Cell(region=+S1 & -S2)\n"
    assert ids(loaded, text) == ids(tokenizer, text)


def test_lines_merge_more_than_words(rows):
    lines, words = (train_tokenizer(texts(rows), 600, kind) for kind in ("lines", "bytelevel"))
    sample = [*texts(rows)]
    assert sum(len(ids(lines, t)) for t in sample) < 0.8 * sum(len(ids(words, t)) for t in sample)


def test_bad_settings():
    with pytest.raises(CsgptError, match="pretokenizer"):
        train_tokenizer(["a"], 600, "words")
    with pytest.raises(CsgptError, match="vocab_size"):
        train_tokenizer(["a"], 100)
