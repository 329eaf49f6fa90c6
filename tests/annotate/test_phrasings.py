"""The note in other words: the tables cover the describer, keep the training and held-out words
apart, say each piece, count and placement of the note, and are drawn the same for the same row."""

import pytest

from csgpt.annotate.describe import MAX_FEATURES, describe_cells
from csgpt.annotate.following import NOUNS, PLACEMENTS
from csgpt.annotate.phrasings import HELDOUT, TRAINING, phrase, row_seed
from csgpt.errors import CsgptError
from csgpt.examples import EXAMPLES

TABLES = {"train": TRAINING, "heldout": HELDOUT}
SLOTS = ("nouns", "details", "placements")


def notes():
    for build in EXAMPLES.values():
        cells = build().cells
        for k in range(1, len(cells)):
            yield describe_cells(cells[:k], cells[k:])


NOTES = [*{n.text: n for n in notes()}.values()]


def words(table, slot):
    return [w for choices in getattr(table, slot).values() for w in choices]


def test_the_tables_cover_every_noun_and_placement_of_the_describer():
    for table in TABLES.values():
        assert set(table.nouns) == set(NOUNS)
        assert set(table.placements) == set(PLACEMENTS)


@pytest.mark.parametrize("slot", SLOTS)
def test_a_word_stands_for_one_thing_and_held_out_words_are_never_trained_on(slot):
    for table in TABLES.values():
        assert len(set(words(table, slot))) == len(words(table, slot))  # no two things share a word
    assert not set(words(HELDOUT, slot)) & set(words(TRAINING, slot))
    assert not set(words(HELDOUT, slot)) & set(getattr(TRAINING, slot))  # nor the describer's own
    assert not set(HELDOUT.frames) & set(TRAINING.frames)


def test_the_describer_phrasing_is_the_note_and_a_row_always_reads_the_same():
    for note in NOTES:
        assert phrase(note, "describer", 1) == note.text
        for kind in TABLES:
            assert phrase(note, kind, 7) == phrase(note, kind, 7)
    assert row_seed({"input": "a", "output": "b"}) == row_seed({"input": "a", "output": "b", "text": "x"})
    assert row_seed({"input": "a", "output": "b"}) != row_seed({"input": "a", "output": "c"})


@pytest.mark.parametrize("kind", sorted(TABLES))
def test_a_phrasing_says_every_piece_count_and_placement_of_the_note(kind):
    table = TABLES[kind]
    spelt = {2: "two", 3: "three", 4: "four", 5: "five", 6: "six"}
    for note in NOTES:
        for seed in range(20):
            text = phrase(note, kind, seed)
            assert "\n" not in text
            for f in note.features[:MAX_FEATURES]:
                count = spelt[f.count] if table.spelt and f.count > 1 else str(f.count)
                said = [(f"{count} {w}" if f.count > 1 else w) in text for w in table.nouns[f.noun]]
                assert any(said), (note.text, text)
                if f.placement:
                    assert any(p in text for p in table.placements[f.placement]), (note.text, text)


@pytest.mark.parametrize("kind", sorted(TABLES))
def test_over_many_rows_every_choice_is_seen(kind):
    table = TABLES[kind]
    note = next(n for n in NOTES if n.text == "cylindrical boss on top")
    seen = {phrase(note, kind, seed) for seed in range(200)}
    for choice in (*table.nouns["cylindrical boss"], *table.placements["on top"]):
        assert any(choice in text for text in seen), choice
    for frame in table.frames:
        head, _, tail = frame.partition("{note}")
        assert any(text.startswith(head) and text.endswith(tail) for text in seen), frame
    assert not seen & {phrase(note, "train" if kind == "heldout" else "heldout", s) for s in range(200)}


def test_a_held_out_phrasing_is_never_a_training_one():
    for note in NOTES:
        trained = {phrase(note, "train", seed) for seed in range(100)}
        assert not trained & {phrase(note, "heldout", seed) for seed in range(100)}
        assert note.text not in {phrase(note, "heldout", seed) for seed in range(100)}


def test_unknown_phrasings_are_refused():
    with pytest.raises(CsgptError, match="phrasings must be one of"):
        phrase(NOTES[0], "poetry", 1)


def test_several_pieces_that_have_details_are_plural():
    from csgpt.annotate.describe import Feature, Note

    plates = Feature(count=2, noun="upright plate", details=("a through hole",), placement="", volume=1.0)
    note = Note("2 upright plates with a through hole each", (plates,), ())
    texts = {phrase(note, "heldout", seed) for seed in range(60)}
    assert any("that have" in t for t in texts) and not any("that has" in t for t in texts)
