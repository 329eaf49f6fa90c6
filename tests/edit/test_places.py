from csgpt.edit.checks import judge_edit
from csgpt.edit.edit import EditCandidate, _preference, _Said
from csgpt.edit.places import Place, in_prompt_frame, named_places, names_at, places_edited
from csgpt.script import read_script

# A 40 x 20 x 5 plate with two through holes, at x=10 and x=30.
PLATE = """import openmc
S1 = openmc.XPlane(x0=0.0)
S2 = openmc.XPlane(x0=20.0)
S3 = openmc.XPlane(x0=40.0)
S4 = openmc.YPlane(y0=0.0)
S5 = openmc.YPlane(y0=20.0)
S6 = openmc.ZPlane(z0=0.0)
S7 = openmc.ZPlane(z0=5.0)
S8 = openmc.ZCylinder(x0=10.0, y0=10.0, r=3.0)
S9 = openmc.ZCylinder(x0=30.0, y0=10.0, r=3.0)
C1 = openmc.Cell(region=+S1 & -S2 & +S4 & -S5 & +S6 & -S7 & +S8)
C2 = openmc.Cell(region=+S2 & -S3 & +S4 & -S5 & +S6 & -S7 & +S9)
"""
NARROW_LEFT = "# change: S8\nS8 = openmc.ZCylinder(x0=10.0, y0=10.0, r=3.0 - 1.0)\n"
NARROW_RIGHT = "# change: S9\nS9 = openmc.ZCylinder(x0=30.0, y0=10.0, r=3.0 - 1.0)\n"
MOVE_LEFT = "# change: S8\nS8 = openmc.ZCylinder(x0=10.0 + 2.0, y0=10.0, r=3.0)\n"


def test_the_places_an_instruction_names_are_read():
    assert named_places("remove the boss at (15, 5, 6.5)") == (Place(((0, 15.0), (1, 5.0), (2, 6.5))),)
    assert named_places("move the hole at (x=18.5, y=73.0) to (x=20.5, y=73.0)") == (
        Place(((0, 18.5), (1, 73.0))),
        Place(((0, 20.5), (1, 73.0))),
    )
    assert named_places("make the plate 2 mm thicker") == ()
    assert named_places("remove the boss at (25, 35)") == (Place(((0, 25.0), (1, 35.0))),)  # two numbers: x and y


def test_places_move_into_the_prompts_frame_and_nothing_else_does():
    said = "make the hole at (x=118.5, y=73.0) 2 mm narrower, and the pin at (110, -5, 0.5)"
    assert in_prompt_frame(said, (-100.0, 0.0, 0.0)) == (
        "make the hole at (x=18.5, y=73.0) 2 mm narrower, and the pin at (10.0, -5.0, 0.5)"
    )
    assert in_prompt_frame(said, (0.0, 0.0, 0.0)) is said  # already there: word for word
    assert in_prompt_frame("remove the boss at (25, 35)", (-5.0, -10.0, -2.0)) == "remove the boss at (20.0, 25.0)"


def test_a_change_edits_at_a_place_when_a_changed_surface_passes_through_it():
    part = read_script(PLATE)
    left, right, moved_to = Place(((0, 10.0), (1, 10.0))), Place(((0, 30.0), (1, 10.0))), Place(((0, 12.0),))
    for text, places, at in (
        (NARROW_LEFT, [left], 1),
        (NARROW_RIGHT, [left], 0),
        (NARROW_RIGHT, [right], 1),
        (MOVE_LEFT, [left, moved_to], 2),  # the hole moved from one place to the other
        (NARROW_LEFT, [Place(((2, 5.0),))], 0),  # no cylinder across z: a place on z names no hole of this part
        ("# change: S2\nS2 = openmc.XPlane(x0=20.0 + 1.0)\n", [Place(((0, 20.0), (1, 10.0)))], 0),  # no hole there
        ("# change: S2\nS2 = openmc.XPlane(x0=20.0 + 1.0)\n", [Place(((0, 20.0),))], 1),  # the face at x=20
    ):
        verdict = judge_edit(text, part)
        assert verdict.passed, verdict.problems
        assert places_edited(verdict.answer, part, places) == at, (text, places)


def test_a_removal_edits_at_a_place_its_cells_box_holds():
    part = read_script(PLATE)
    verdict = judge_edit("# remove: C2\n", part)
    assert verdict.passed, verdict.problems
    assert places_edited(verdict.answer, part, [Place(((0, 30.0), (1, 10.0), (2, 2.5)))]) == 1
    assert places_edited(verdict.answer, part, [Place(((0, 10.0), (1, 10.0), (2, 2.5)))]) == 0


def test_answers_at_the_named_place_rank_before_likelier_ones_elsewhere():
    part = read_script(PLATE)
    likely = EditCandidate(NARROW_RIGHT, -0.5, judge_edit(NARROW_RIGHT, part), line_log_prob=-0.4)
    unlikely = EditCandidate(NARROW_LEFT, -3.0, judge_edit(NARROW_LEFT, part), line_log_prob=-2.9)
    said = "make the hole at (x=10.0, y=10.0) 2 mm narrower"
    assert max([likely, unlikely], key=lambda c: _preference(c, part, _Said.of(said))) is unlikely
    assert max([likely, unlikely], key=lambda c: _preference(c, part, _Said.of("make a hole 2 mm narrower"))) is likely


def test_the_steps_a_number_may_move_by_come_from_the_instruction():
    from csgpt.edit.steps import instruction_numbers, steps_for

    said = "move the hole at (x=18.5, y=73.0) 0.5 mm along -x"
    assert instruction_numbers(said) == ((0.5,), ((0, 18.5), (1, 73.0)))  # the sizes; the place's coordinates apart
    assert instruction_numbers("make the plate thicker") == ((), ())
    assert steps_for(instruction_numbers("2 mm narrower"), 3.0) == ("1.0", "2.0")  # 2, half of it; 3 less 2, less 1
    steps = steps_for(instruction_numbers("from 10 mm to 12 mm"), 10.0)
    assert "2.0" in steps and "1.0" in steps and "0.0" not in steps  # the difference, half of it; never no move
    assert steps_for(instruction_numbers("move the hole at (x=8.0, y=40.0) to (x=10.0, y=40.0)"), 8.0, 0) == ("2.0",)
    assert "38.3" not in steps_for(instruction_numbers("make the hole at (x=38.5, y=18.75) 0.2 mm wider"), 5.0)
    assert steps_for(((), ()), 5.0) == ()


def test_the_names_at_a_place_are_the_cells_holding_it_and_the_surfaces_through_it():
    part = read_script(PLATE)
    assert names_at(part, named_places("make the hole at (x=30.0, y=10.0) wider")) == (["C2"], ["S9"])
    assert names_at(part, named_places("remove the part at (5, 5, 2.5)")) == (["C1"], [])
