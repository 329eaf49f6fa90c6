import math

import numpy as np
import pytest

from csgpt.csg.area import interval_complement, interval_intersection, region_area


def monte_carlo(u, v, discs=(), holes=(), u_bands=(), v_bands=(), n=400_000, seed=0):
    rng = np.random.default_rng(seed)
    p = rng.uniform([u[0], v[0]], [u[1], v[1]], (n, 2))
    keep = np.ones(n, bool)
    for cu, cv, r in discs:
        keep &= (p[:, 0] - cu) ** 2 + (p[:, 1] - cv) ** 2 <= r * r
    for cu, cv, r in holes:
        keep &= (p[:, 0] - cu) ** 2 + (p[:, 1] - cv) ** 2 >= r * r
    for a, b in u_bands:
        keep &= ~((p[:, 0] > a) & (p[:, 0] < b))
    for a, b in v_bands:
        keep &= ~((p[:, 1] > a) & (p[:, 1] < b))
    area = (u[1] - u[0]) * (v[1] - v[0])
    share = keep.mean()
    return share * area, 4.0 * area * math.sqrt(share * (1 - share) / n) + 1e-9


def test_closed_forms():
    assert region_area((0, 10), (0, 5)) == 50
    assert region_area((-10, 10), (-10, 10), [(0, 0, 3)]) == pytest.approx(9 * math.pi, rel=1e-12)
    assert region_area((-10, 10), (-10, 10), [], [(0, 0, 3)]) == pytest.approx(400 - 9 * math.pi, rel=1e-12)
    assert region_area((0, 10), (-10, 10), [(0, 0, 3)]) == pytest.approx(4.5 * math.pi, rel=1e-12)
    # A quarter disc in the corner of a box, and a lens of two discs.
    assert region_area((0, 5), (0, 5), [(0, 0, 2)]) == pytest.approx(math.pi, rel=1e-12)
    lens = 2 * (math.pi / 3 - math.sqrt(3) / 4)  # two unit discs whose centres are 1 apart
    assert region_area((-5, 5), (-5, 5), [(0, 0, 1), (1, 0, 1)]) == pytest.approx(lens, rel=1e-12)


def test_degenerate_regions_have_no_area():
    assert region_area((0, 10), (0, 0)) == 0
    assert region_area((0, 10), (0, 10), [(20, 20, 1)]) == 0
    assert region_area((-5, 5), (-5, 5), [(0, 0, 2)], [(0, 0, 2)]) == 0  # a disc minus itself
    assert region_area((-5, 5), (-5, 5), [(0, 0, 1), (2, 0, 1)]) == pytest.approx(0, abs=1e-12)  # tangent
    assert region_area((0, 10), (0, 10), u_bands=[(-1, 11)]) == 0


def test_unbounded_region_is_infinite():
    assert region_area((0, math.inf), (0, 1)) == math.inf
    assert region_area((0, math.inf), (-math.inf, math.inf), [(3, 0, 1)]) == pytest.approx(math.pi)


def test_random_regions_match_monte_carlo():
    rng = np.random.default_rng(7)
    for _ in range(30):
        discs = [tuple(rng.uniform([0, 0, 1], [10, 8, 6])) for _ in range(rng.integers(0, 3))]
        holes = [tuple(rng.uniform([0, 0, 1], [10, 8, 4])) for _ in range(rng.integers(0, 3))]
        u_bands = [(a, a + rng.uniform(0.5, 2)) for a in rng.uniform(0, 9, rng.integers(0, 2))]
        v_bands = [(a, a + rng.uniform(0.5, 2)) for a in rng.uniform(0, 7, rng.integers(0, 2))]
        exact = region_area((0, 10), (0, 8), discs, holes, u_bands, v_bands)
        estimate, bound = monte_carlo((0, 10), (0, 8), discs, holes, u_bands, v_bands)
        assert abs(exact - estimate) <= bound, (discs, holes, u_bands, v_bands)


def test_interval_sets():
    assert interval_intersection([(0, 2), (3, 5)], [(1, 4)]) == [(1, 2), (3, 4)]
    assert interval_complement([(1, 2), (1.5, 3)], 0, 4) == [(0, 1), (3, 4)]
    assert interval_complement([], 0, 1) == [(0, 1)]
