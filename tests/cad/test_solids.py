"""Solids of the CAD kernel from cells: general planes whatever the scale of their coefficients."""

import pytest

pytest.importorskip("OCP")

from csgpt.cad.solids import cell_solid, shape_volume  # noqa: E402
from csgpt.csg.cells import Cell, Halfspace  # noqa: E402
from csgpt.csg.surfaces import Plane, XPlane, YPlane, ZPlane  # noqa: E402
from csgpt.errors import GeometryError  # noqa: E402

BOX = (
    Halfspace(XPlane(0.0), 1),
    Halfspace(XPlane(10.0), -1),
    Halfspace(YPlane(0.0), 1),
    Halfspace(YPlane(10.0), -1),
    Halfspace(ZPlane(0.0), 1),
    Halfspace(ZPlane(10.0), -1),
)


@pytest.mark.parametrize("scale", [1.0, 1e-300, 1e300])
def test_a_general_plane_cuts_the_same_whatever_the_scale_of_its_normal(scale):
    # x + y >= 10 keeps half of the 10 mm cube, however small or large a, b and d are.
    plane = Plane(a=scale, b=scale, c=0.0, d=10.0 * scale)
    for sense, kept in ((1, 500.0), (-1, 500.0)):
        cell = Cell((*BOX, Halfspace(plane, sense)))
        assert shape_volume(cell_solid(cell)) == pytest.approx(kept, rel=1e-6)


def test_a_plane_with_no_direction_is_an_error_not_a_crash():
    cell = Cell((*BOX, Halfspace(Plane(a=0.0, b=0.0, c=0.0, d=1.0), 1)))
    with pytest.raises(GeometryError, match="no direction"):
        cell_solid(cell)
