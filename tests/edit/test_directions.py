from csgpt.edit.checks import judge_edit
from csgpt.edit.directions import agreements, said_moves, said_volume_change
from csgpt.script import read_script
from tests.edit.test_places import PLATE


def test_the_words_say_which_way_the_part_changes():
    for said, way in (
        ("make the plate 5 mm thicker", 1),
        ("make the plate 2 mm thinner", -1),
        ("increase the height of the bosses by 10 mm", 1),
        ("make the hole 2 mm wider", -1),  # a hole is where material is not
        ("make the bolt holes 2 mm narrower", 1),
        ("reduce the diameter of the pin at (x=1.0, y=2.0) by 0.2 mm", -1),
        ("change the thickness of the plate from 10 mm to 12 mm", 1),
        ("make the plate 12 mm thick", 0),  # needs the old thickness: not said
        ("remove the boss", 0),
        ("move the hole at (x=10.0, y=10.0) 2 mm along +x", 0),
    ):
        assert said_volume_change(said) == way, said
    assert said_moves("move the hole 2 mm along +x") == ((0, 1),)
    assert said_moves("shift the pin by 0.5 mm in -z") == ((2, -1),)
    assert said_moves("make the hole wider") == ()


def test_an_answer_agrees_when_it_changes_the_part_the_way_the_words_say():
    part = read_script(PLATE)
    wider = judge_edit("# change: S8\nS8 = openmc.ZCylinder(x0=10.0, y0=10.0, r=3.0 + 1.0)\n", part).answer
    narrower = judge_edit("# change: S8\nS8 = openmc.ZCylinder(x0=10.0, y0=10.0, r=3.0 - 1.0)\n", part).answer
    thicker = judge_edit("# change: S7\nS7 = openmc.ZPlane(z0=5.0 + 2.0)\n", part).answer
    moved = judge_edit("# change: S8\nS8 = openmc.ZCylinder(x0=10.0 - 2.0, y0=10.0, r=3.0)\n", part).answer
    assert agreements(wider, part, said_volume_change("make the hole 2 mm wider"), ()) == 1
    assert agreements(narrower, part, said_volume_change("make the hole 2 mm wider"), ()) == 0
    assert agreements(thicker, part, said_volume_change("make the plate 2 mm thicker"), ()) == 1
    assert agreements(thicker, part, said_volume_change("make the plate 2 mm thinner"), ()) == 0
    assert agreements(moved, part, 0, said_moves("move the hole 2 mm along -x")) == 1
    assert agreements(moved, part, 0, said_moves("move the hole 2 mm along +x")) == 0
    assert agreements(wider, part, 0, ()) == 0  # nothing said: nothing to agree with
