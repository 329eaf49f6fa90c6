"""Ray hits against the cells' own membership test: just past each hit is inside, nothing before it is."""

import numpy as np
import pytest

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.shapes import box, capped_cylinder, cylinder
from csgpt.csg.surfaces import Cylinder, Plane, XPlane, YPlane, ZPlane
from csgpt.errors import UnsupportedSurfaceError
from csgpt.examples import EXAMPLES
from csgpt.render.raycast import RayCell, first_hits

WEDGE = Cell(
    (
        Halfspace(XPlane(0), 1),
        Halfspace(ZPlane(0), 1),
        Halfspace(YPlane(0), 1),
        Halfspace(YPlane(5), -1),
        Halfspace(Plane(0.6, 0.0, 0.8, 4.8), -1),  # 0.6 x + 0.8 z < 4.8 closes it: x < 8, z < 6
    )
)
"""A wedge that only its tilted plane closes: no axis plane bounds it in x or z from above."""

CELLS = [c for make in EXAMPLES.values() for c in make().cells] + [
    box((0, 0, 0), (10, 10, 10), holes=[cylinder(0, (5, 5), 3), cylinder(2, (0, 0), 4)]),  # a hole and a corner cut
    Cell(capped_cylinder(2, (0, 0), 10, 0, 5).halfspaces + (Halfspace(cylinder(0, (0, 2.5), 2), 1),)),  # cross hole
    WEDGE,
    # a tetrahedron of three axis planes and one tilted plane, its normal not unit
    Cell((Halfspace(XPlane(0), 1), Halfspace(YPlane(0), 1), Halfspace(ZPlane(0), 1), Halfspace(Plane(1, 2, 3, 6), -1))),
    # a cylinder cut slantwise at both ends, with a slanted hole-free chamfer along its side
    Cell(
        capped_cylinder(2, (0, 0), 5, -20, 20).halfspaces
        + (Halfspace(Plane(0.3, 0.0, 0.953939, 4.0), -1), Halfspace(Plane(0.0, 0.5, 0.866025, -3.0), 1))
        + (Halfspace(Plane(0.707107, 0.707107, 0.0, 3.0), -1),)
    ),
]


def rays(cell, count, rng, precision=np.float64):
    lo, hi = np.array(RayCell.of(cell).box()).T
    centre, radius = 0.5 * (lo + hi), 0.6 * np.linalg.norm(hi - lo) + 1.0
    direction = rng.normal(size=3)
    direction /= np.linalg.norm(direction)
    targets = centre + (rng.random((count, 3)) - 0.5) * (hi - lo) * 1.2
    return (targets - 2 * radius * direction).astype(precision), direction


@pytest.mark.parametrize("index", range(len(CELLS)))
def test_first_hit_is_where_the_ray_enters(index):
    rng = np.random.default_rng(index)
    cell = CELLS[index]
    size = np.ptp(np.array(RayCell.of(cell).box()), axis=1).max()
    for _ in range(4):
        origins, direction = rays(cell, 400, rng)
        t, which = first_hits(RayCell.of(cell), origins, direction)
        hit = np.isfinite(t)
        assert hit.any() and (which[hit] >= 0).all() and (which[~hit] == -1).all()
        eps = 1e-6 * size
        assert cell.contains(origins[hit] + (t[hit] + eps)[:, None] * direction).mean() > 0.99
        # march along each ray up to its hit (or through the whole box): never inside before it
        steps = np.linspace(0.0, 1.0, 400)[:, None]
        end = np.where(hit, t - eps, 4 * size + 4.0)
        points = origins[None] + (steps * end[None])[..., None] * direction
        assert not cell.contains(points).any()


def test_float32_rays_agree_with_float64():
    rng = np.random.default_rng(7)
    cell = CELLS[0]
    origins, direction = rays(cell, 1000, rng)
    t64, w64 = first_hits(RayCell.of(cell), origins, direction)
    t32, w32 = first_hits(RayCell.of(cell), origins.astype(np.float32), direction)
    both = np.isfinite(t64) & np.isfinite(t32)
    assert both.sum() > 0.95 * np.isfinite(t64).sum()
    assert np.allclose(t32[both], t64[both], atol=1e-3)


def test_a_cell_closed_by_a_tilted_plane_has_its_true_box():
    assert np.allclose(RayCell.of(WEDGE).box(), [(0, 8), (0, 5), (0, 6)])
    tetrahedron = RayCell.of(CELLS[-2])
    assert np.allclose(tetrahedron.box(), [(0, 6), (0, 3), (0, 2)])
    assert Plane(1, 2, 3, 6) in tetrahedron.surfaces
    open_side = Cell((Halfspace(ZPlane(0), 1), Halfspace(Plane(0.6, 0.0, 0.8, 4.8), -1)))
    assert RayCell.of(open_side).box()[0] == (-np.inf, 8.0)


def test_rays_through_a_tilted_face_name_its_plane():
    cell = RayCell.of(WEDGE)
    origins = np.array([[2.0, 2.5, 50.0], [7.0, 2.5, 50.0], [9.0, 2.5, 50.0]])
    t, which = first_hits(cell, origins, np.array([0.0, 0.0, -1.0]))
    # straight down onto the slope: z = (4.8 - 0.6 x) / 0.8
    assert np.allclose(t[:2], [50.0 - 4.5, 50.0 - 0.75]) and np.isinf(t[2])
    assert [cell.surfaces[k] for k in which[:2]] == [Plane(0.6, 0.0, 0.8, 4.8)] * 2 and which[2] == -1


def test_tilted_cylinders_are_refused():
    with pytest.raises(UnsupportedSurfaceError, match="Cylinder"):
        RayCell.of(Cell((Halfspace(Cylinder(0, 0, 0, 1, 1, 1, 0), -1),)))
