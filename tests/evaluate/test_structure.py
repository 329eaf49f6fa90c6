"""The masked form of a completion, and comparing two forms with and without their numbers."""

from csgpt.csg import Cell, Halfspace, XPlane, ZCylinder, ZPlane
from csgpt.evaluate import PARAMETER_TOLERANCE, completion_form, same_parameters, same_structure

INPUT = {"S1": ZPlane(0.0), "S2": ZPlane(10.0)}


def boss(r, top=25.0):
    return Cell((Halfspace(ZCylinder(5.0, 5.0, r), -1), Halfspace(INPUT["S2"], 1), Halfspace(ZPlane(top), -1)))


def test_the_form_is_the_writers_text_with_numbers_masked():
    form = completion_form([boss(3.0)], INPUT, input_cells=1)
    assert form.lines == (
        "S3 = openmc.ZCylinder(x0=#, y0=#, r=#)",
        "S4 = openmc.ZPlane(z0=#)",
        "C2 = openmc.Cell(region=-S3 & +S2 & -S4)",
    )
    assert form.new_surfaces == (ZCylinder(5.0, 5.0, 3.0), ZPlane(25.0))


def test_numbers_are_masked_but_types_and_references_are_not():
    a = completion_form([boss(3.0)], INPUT, 1)
    assert same_structure(a, completion_form([boss(4.0, top=30.0)], INPUT, 1))
    assert same_parameters(a, completion_form([boss(3.0 + 0.9 * PARAMETER_TOLERANCE)], INPUT, 1))
    assert not same_parameters(a, completion_form([boss(3.0 + 1.1 * PARAMETER_TOLERANCE)], INPUT, 1))
    x_top = Cell((*boss(3.0).halfspaces[:2], Halfspace(XPlane(25.0), -1)))
    assert not same_structure(a, completion_form([x_top], INPUT, 1))
    on_s1 = Cell((boss(3.0).halfspaces[0], Halfspace(INPUT["S1"], 1), boss(3.0).halfspaces[2]))
    assert not same_structure(a, completion_form([on_s1], INPUT, 1))
    assert not same_structure(a, completion_form([boss(3.0), boss(3.0)], INPUT, 1))
