import re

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


TEXT_LINES = [
    "# text: cylindrical boss on top\n",
    "# text: a round boss on the top face\n",
    "# text: please add 2 plates (1 with a through-hole), all underneath, to this part.\n",
]


def test_words_keep_the_words_of_a_text_apart(rows):
    tokenizer = train_tokenizer([*texts(rows), *TEXT_LINES * 50], 600, "words")
    for line in TEXT_LINES:
        tokens = [tokenizer.decode([i]) for i in ids(tokenizer, line)]
        assert "".join(tokens) == line
        assert not [t for t in tokens if re.search(r"[A-Za-z)][ ,]+[A-Za-z(]", t)], tokens
        assert not [t for t in tokens if "# text" in t and t != "# text:"], tokens
    assert [tokenizer.decode([i]) for i in ids(tokenizer, "# text: cylindrical boss on top\n")][-3:] == [
        " on",
        " top",
        "\n",
    ]


def test_words_split_script_lines_as_lines_does(rows):
    from csgpt.train.tokenizer import _pre_tokenizer

    lines, words = _pre_tokenizer("lines"), _pre_tokenizer("words")
    for r in rows:
        for line in target_text(r["output"]).splitlines(keepends=True):
            assert words.pre_tokenize_str(line) == lines.pre_tokenize_str(line), line


def test_bad_settings():
    with pytest.raises(CsgptError, match="pretokenizer"):
        train_tokenizer(["a"], 600, "sentences")
    with pytest.raises(CsgptError, match="vocab_size"):
        train_tokenizer(["a"], 100)
