"""The kernel route of the conversion's checks: solids built once, each refereed by a sampled volume."""

import math

import pytest

from csgpt.csg import Cell, Halfspace, XPlane, YPlane, ZCylinder, ZPlane, cell_volume, check_part
from csgpt.csg.surfaces import Plane

pytest.importorskip("OCP")

from csgpt.cad.checks import KernelCells, cell_volumes, check_cells  # noqa: E402
from csgpt.cad.reference import monte_carlo_volume  # noqa: E402

# A piece of ABC part 00008422 (mm): between two cylinders that touch the plane y = -28.276933,
# with GEOUNED's chord plane of the first cylinder running through the point where it touches.
# The kernel's default build of this cell comes out empty; GEOUNED's own solid of the piece
# has 173.1814 mm^3.
SLIPPING = Cell(
    (
        Halfspace(ZCylinder(x0=5.0, y0=-23.276933, r=5.0), 1),
        Halfspace(Plane(a=0.6, b=0.8, c=0.0, d=-11.024671), -1),
        Halfspace(Plane(a=0.8658725768679273, b=-0.5002646106093209, c=0.0, d=18.475312), 1),
        Halfspace(ZPlane(z0=29.556962), 1),
        Halfspace(ZPlane(z0=34.306962), -1),
        Halfspace(YPlane(y0=-28.276933), 1),
        Halfspace(ZCylinder(x0=20.0, y0=-23.276933, r=5.0), 1),
    )
)


def test_a_solid_the_kernel_empties_is_built_again_until_its_volume_is_plausible():
    kernel = KernelCells([SLIPPING])
    volume = kernel.volume(SLIPPING)
    assert volume == pytest.approx(173.1814, rel=1e-5)
    estimate, sigma = monte_carlo_volume(SLIPPING, kernel.world)
    assert abs(volume - estimate) < 5 * sigma


def test_solids_are_built_once_and_kept_for_every_check():
    tilted = Halfspace(Plane(a=1.0, b=1.0, c=0.0, d=10.0), -1)  # x + y < 10
    box = (Halfspace(XPlane(0.0), 1), Halfspace(YPlane(0.0), 1), Halfspace(ZPlane(0.0), 1), Halfspace(ZPlane(1.0), -1))
    inside = Cell(box + (tilted,))
    beyond = Cell(
        (Halfspace(XPlane(10.0), -1), Halfspace(YPlane(10.0), -1), -tilted) + box
    )  # the other half of the 10 x 10 square
    kernel = KernelCells([inside, beyond])
    assert cell_volumes([inside, beyond], kernel) == pytest.approx([50.0, 50.0], rel=1e-9)
    solid = kernel.solid(inside)
    report = kernel.check([inside, beyond])
    assert kernel.solid(inside) is solid
    assert report.overlap_free and report.connected and report.contacts[0, 1] == pytest.approx(10 * math.sqrt(2))
    assert not kernel.check([inside, beyond], contacts=False).contacts


def test_tilted_planes_take_the_exact_route():
    tilted = Halfspace(Plane(a=1.0, b=1.0, c=0.0, d=10.0), -1)  # x + y < 10
    box = (Halfspace(XPlane(0.0), 1), Halfspace(YPlane(0.0), 1), Halfspace(ZPlane(0.0), 1), Halfspace(ZPlane(1.0), -1))
    inside = Cell(box + (tilted,))
    beyond = Cell((Halfspace(XPlane(10.0), -1), Halfspace(YPlane(10.0), -1), -tilted) + box)
    assert check_cells([inside, beyond]) == check_part([inside, beyond])
    assert check_cells([inside, beyond]).contacts[0, 1] == pytest.approx(10 * math.sqrt(2), rel=1e-12)


def test_axis_aligned_cells_take_the_exact_route():
    cell = Cell(
        (Halfspace(ZCylinder(x0=0.0, y0=0.0, r=1.0), -1), Halfspace(ZPlane(0.0), 1), Halfspace(ZPlane(2.0), -1))
    )
    assert cell_volumes([cell]) == [cell_volume(cell)] == pytest.approx([2 * math.pi])
