"""Ray hits against the cells' own membership test: just past each hit is inside, nothing before it is."""

import numpy as np
import pytest

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.shapes import box, capped_cylinder, cylinder
from csgpt.csg.surfaces import Plane
from csgpt.errors import UnsupportedSurfaceError
from csgpt.examples import EXAMPLES
from csgpt.render.raycast import RayCell, first_hits

CELLS = [c for make in EXAMPLES.values() for c in make().cells] + [
    box((0, 0, 0), (10, 10, 10), holes=[cylinder(0, (5, 5), 3), cylinder(2, (0, 0), 4)]),  # a hole and a corner cut
    Cell(capped_cylinder(2, (0, 0), 10, 0, 5).halfspaces + (Halfspace(cylinder(0, (0, 2.5), 2), 1),)),  # cross hole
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


def test_general_surfaces_are_refused():
    with pytest.raises(UnsupportedSurfaceError):
        RayCell.of(Cell((Halfspace(Plane(1, 1, 0, 3), -1),)))
