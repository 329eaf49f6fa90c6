"""Real OpenMC against the core: the same cell for every point, the same overlapping pixels.

Every script goes to OpenMC once, with all its points and slices; the calls run side by side.
Points and pixel centres keep away from every face, where OpenMC's ``find_cell``
and ``slice_data`` break ties differently from each other and from the core's strict insides.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

from csgpt.crosscheck.bridge import ENV_VAR, MAKE_ENV, Basis, OpenMCResult, Slice, find_openmc_python, run_openmc
from csgpt.csg import AxisCylinder, AxisPlane, Part, Plane
from csgpt.csg.aligned import align
from csgpt.csg.shapes import box, capped_cylinder
from csgpt.csg.surfaces import other_axes
from csgpt.errors import CsgptError
from csgpt.examples import EXAMPLES
from csgpt.script import write_pair, write_script

PYTHON = find_openmc_python()
needs_openmc = pytest.mark.skipif(PYTHON is None, reason=f"no OpenMC environment: run `{MAKE_ENV}` (or set {ENV_VAR})")

CLEARANCE = 1e-3
"""How far (mm) points stay from every plane offset and cylinder radius."""

PIXEL_CLEARANCE = 1e-5
"""How far (mm) pixel centres stay from them: a grid of 0.3 mm pixels cannot keep 1e-3 from a
circle of 40 mm (some 5 centres fall that close), and 1e-5 is still far from a tie: there a
cylinder's function (d^2 - r^2) is about 2 r 1e-5, some nine orders above double rounding."""

POINTS = 2000
MARGIN = 2.0
"""How far (mm) the sampled box reaches beyond the part's bounding box, so outside points are tested too."""

BASES: tuple[Basis, ...] = ("xy", "xz", "yz")
NUDGE = np.array([0.0137, 0.0213, 0.0171])
"""Moves a slice's origin off the round numbers the parts are made of."""


def overlapping_part() -> Part:
    """Two boxes that overlap, and a cylinder crossing the first box."""
    return Part(
        (
            box((0, 0, 0), (20, 20, 10)),
            box((12, 6, 2), (32, 14, 8)),
            capped_cylinder(1, (5, 5), 3, -10, 30),
        )
    )


def face_distance(part: Part, points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Each point's distance to the nearest plane or cylinder side of the part."""
    distance = np.full(points.shape[:-1], np.inf)
    for s in part.surfaces:
        if isinstance(s, AxisPlane):
            d = np.abs(points[..., s.axis] - s.offset)
        elif isinstance(s, AxisCylinder):
            u, v = other_axes(s.axis)
            d = np.abs(np.hypot(points[..., u] - s.center[0], points[..., v] - s.center[1]) - s.r)
        elif isinstance(s, Plane):
            d = np.abs(s.evaluate(points)) / float(np.linalg.norm([s.a, s.b, s.c]))
        else:
            raise TypeError(f"no face distance for {s!r}")
        distance = np.minimum(distance, d)
    return distance


def bounds(part: Part) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    boxes = np.array([align(c).box for c in part.cells])  # (cells, axis, lo/hi)
    return boxes[:, :, 0].min(axis=0), boxes[:, :, 1].max(axis=0)


def sample_points(part: Part, seed: int) -> NDArray[np.float64]:
    lo, hi = bounds(part)
    rng = np.random.default_rng(seed)
    points = rng.uniform(lo - MARGIN, hi + MARGIN, size=(2 * POINTS, 3))
    points = points[face_distance(part, points) >= CLEARANCE][:POINTS]
    assert len(points) == POINTS
    return points


def slices_through(part: Part, centre: NDArray[np.float64] | None = None) -> list[Slice]:
    """One slice per basis through ``centre`` (the bounding box's by default), every pixel centre off the faces."""
    lo, hi = bounds(part)
    size = hi - lo + 2 * MARGIN
    origin = (lo + hi) / 2 if centre is None else centre
    slices = []
    for basis in BASES:
        u, v = ("xyz".index(a) for a in basis)
        pixels = (int(size[u] / 0.3), int(size[v] / 0.3))
        for attempt in range(20):
            o = origin + NUDGE * (attempt + 1)
            s = Slice((o[0], o[1], o[2]), (size[u], size[v]), basis, pixels)
            if face_distance(part, s.centres()).min() >= PIXEL_CLEARANCE:
                break
        else:
            raise AssertionError(f"no {basis} slice of {part} keeps its pixel centres off the faces")
        slices.append(s)
    return slices


def core_names(part: Part, points: NDArray[np.float64]) -> list[str | None]:
    return [None if i < 0 else f"C{i + 1}" for i in part.cell_index(points)]


def core_overlaps(part: Part, s: Slice) -> int:
    centres = s.centres()
    inside = sum(c.contains(centres).astype(int) for c in part.cells)
    return int(np.count_nonzero(inside >= 2))


def split(part: Part) -> int:
    return len(part) // 2


PARTS = {name: make() for name, make in EXAMPLES.items()}
PAIRED = [name for name, part in PARTS.items() if len(part) >= 2]
POINTS_OF = {name: sample_points(part, seed) for seed, (name, part) in enumerate(PARTS.items())}
SLICES_OF = {name: slices_through(part) for name, part in PARTS.items()}
OVERLAPPING = overlapping_part()
OVERLAP_SLICES = [
    *slices_through(OVERLAPPING),  # through the middle of the boxes' overlap
    *slices_through(OVERLAPPING, np.array([5.0, 10.0, 5.0])),  # along the cylinder's axis
    *slices_through(OVERLAPPING, np.array([18.0, 3.0, 7.5])),  # off every centre
]


def requests() -> Iterator[tuple[str, str, NDArray[np.float64], list[Slice]]]:
    """(key, script, points, slices) for every OpenMC call of this file."""
    for name, part in PARTS.items():
        yield name, write_script(part.cells), POINTS_OF[name], SLICES_OF[name]
    for name in PAIRED:
        cells, k = PARTS[name].cells, split(PARTS[name])
        input_text, output_text = write_pair(cells[:k], cells[k:])
        yield f"{name}/pair", input_text + output_text, POINTS_OF[name], []
    yield "overlapping", write_script(OVERLAPPING.cells), np.empty((0, 3)), OVERLAP_SLICES


@pytest.fixture(scope="module")
def answers() -> dict[str, OpenMCResult]:
    calls = list(requests())
    with ThreadPoolExecutor(max_workers=min(4, os.cpu_count() or 1)) as pool:
        results = pool.map(lambda r: run_openmc(r[1], r[2], r[3], python=PYTHON), calls)
        return {key: result for (key, *_), result in zip(calls, results, strict=True)}


def disagreements(points: NDArray[np.float64], openmc: tuple[str | None, ...], core: list[str | None]) -> list[str]:
    return [f"{p.tolist()}: OpenMC {o}, core {c}" for p, o, c in zip(points, openmc, core, strict=True) if o != c]


@needs_openmc
@pytest.mark.parametrize("name", PARTS)
def test_openmc_finds_the_cores_cells(name: str, answers: dict[str, OpenMCResult]) -> None:
    core = core_names(PARTS[name], POINTS_OF[name])
    assert disagreements(POINTS_OF[name], answers[name].cells, core) == []
    assert {c for c in core if c} == {f"C{i + 1}" for i in range(len(PARTS[name]))}  # every cell was hit
    assert None in core


@needs_openmc
@pytest.mark.parametrize("name", PAIRED)
def test_pair_runs_as_one_script(name: str, answers: dict[str, OpenMCResult]) -> None:
    core = core_names(PARTS[name], POINTS_OF[name])
    assert disagreements(POINTS_OF[name], answers[f"{name}/pair"].cells, core) == []


@needs_openmc
@pytest.mark.parametrize("name", PARTS)
def test_examples_have_no_overlaps(name: str, answers: dict[str, OpenMCResult]) -> None:
    core = [core_overlaps(PARTS[name], s) for s in SLICES_OF[name]]
    assert list(answers[name].overlaps) == core == [0] * len(BASES)


@needs_openmc
def test_openmc_counts_the_cores_overlapping_pixels(answers: dict[str, OpenMCResult]) -> None:
    core = [core_overlaps(OVERLAPPING, s) for s in OVERLAP_SLICES]
    assert list(answers["overlapping"].overlaps) == core
    assert sum(n > 0 for n in core) >= 6, core  # the slices do cross the overlaps


@needs_openmc
def test_probe_failure_is_a_csgpt_error() -> None:
    with pytest.raises(CsgptError, match="defines no C<n> cells"):
        run_openmc("import openmc\n", [[0.0, 0.0, 0.0]], python=PYTHON)


def test_missing_interpreter_names_the_fix(tmp_path: Path) -> None:
    with pytest.raises(CsgptError, match=MAKE_ENV):
        run_openmc("import openmc\n", python=tmp_path / "python")


def test_env_var_wins(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "python"))
    assert find_openmc_python() == tmp_path / "python"


def test_slice_centres_are_openmcs_pixel_centres() -> None:
    s = Slice((1.0, 2.0, 3.0), (4.0, 2.0), "xz", (4, 2))
    centres = s.centres()
    assert centres.shape == (2, 4, 3)
    assert centres[0, :, 0].tolist() == [-0.5, 0.5, 1.5, 2.5]
    assert centres[:, 0, 2].tolist() == [2.5, 3.5]
    assert np.all(centres[..., 1] == 2.0)
