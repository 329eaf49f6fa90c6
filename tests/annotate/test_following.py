"""Reading the describer's notes back into facts, and scoring completions against a text."""

import pytest

from csgpt.annotate.describe import MAX_FEATURES, describe_cells
from csgpt.annotate.following import Named, TextFacts, named_features
from csgpt.evaluate import read_text, text_following
from csgpt.examples import EXAMPLES
from csgpt.script.writer import write_pair

PLATE, BOSS = EXAMPLES["boss_plate"]().cells
INPUT, TRUTH = write_pair([PLATE], [BOSS])


def test_reading_the_describers_phrases():
    assert read_text("plate with 2 through holes and 6 hollow stepped bosses, 2 diameters, on top") == TextFacts(
        (
            Named(1, "plate", ["2 through holes"]),
            Named(6, "hollow stepped boss", ["2 diameters"], "on top"),
        )
    )
    assert read_text("3 pins and 2 upright plates (1 with a through hole), all on top") == TextFacts(
        (Named(3, "pin", [], "on top"), Named(2, "upright plate", ["1 through hole"], "on top", having=1))
    )
    facts = read_text("2 plates, rod around a cylinder and 3 more pieces")
    assert facts == TextFacts((Named(2, "plate", []), Named(1, "rod", [], "around a cylinder")), more=3)
    assert facts.pieces == 6
    assert read_text("cube with cutouts and a hole") == TextFacts((Named(1, "cube", ["cutouts", "1 hole"]),))
    assert read_text("A plate with two holes!") == TextFacts((Named(1, "plate", ["2 holes"]),))
    assert read_text("some odd shape") == TextFacts(())


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_a_note_reads_back_into_its_own_features(name):
    cells = EXAMPLES[name]().cells
    for cut in range(len(cells)):
        note = describe_cells(cells[:cut], cells[cut:])
        if len(note.features) <= MAX_FEATURES:
            assert read_text(note.text) == named_features(note.features), note.text


def test_the_ground_truth_follows_its_own_text():
    result = text_following(INPUT, TRUTH, "cylindrical boss on top")
    assert result["score"] == 1.0 and result["facts"] == 4 and result["missing"] == []
    assert result["described"] == "cylindrical boss on top" and result["error"] is None


def test_a_plate_is_not_a_boss():
    thin = "S7 = openmc.ZPlane(z0=12.0)\nC2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S6 & -S7)\n"
    result = text_following(INPUT, thin, "cylindrical boss on top")
    assert result["described"] == "plate on top"
    assert result["matched"] == ["1 piece in all"]
    assert result["missing"] == ["cylindrical boss", "1 x cylindrical boss", "cylindrical boss: on top"]
    assert result["score"] == 0.25


def test_details_and_counts_are_facts():
    cells = EXAMPLES["pillar_block"]().cells
    given, truth = write_pair(cells[:5], cells[5:])
    text = "3 pins and 2 upright plates (1 with a through hole), all on top"
    result = text_following(given, truth, text)
    assert result["score"] == 1.0 and result["facts"] == 8
    _, fewer = write_pair(cells[:5], cells[5:7])  # only two of the three pins
    result = text_following(given, fewer, text)
    assert result["missing"] == [
        "3 x pin",
        "upright plate",
        "2 x upright plate",
        "upright plate: 1 through hole (1 of them)",
        "upright plate: on top",
        "5 pieces in all",
    ]
    assert result["score"] == pytest.approx(2 / 8)


def test_no_score_without_words_and_zero_without_a_completion():
    assert text_following(INPUT, TRUTH, "nice")["score"] is None
    broken = text_following(INPUT, "C2 = openmc.Cell(region=-S77)\n", "cylindrical boss on top")
    assert broken["score"] == 0.0 and "S77 is not defined" in broken["error"] and broken["facts"] == 4
    unbounded = text_following(INPUT, "C2 = openmc.Cell(region=+S6)\n", "plate on top")
    assert unbounded["score"] == 0.0 and unbounded["error"].startswith("the describer cannot read the completion")
