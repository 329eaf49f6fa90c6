"""What every family is made of: the part's primitives and steps, round-millimetre draws, and checks.

``draw`` functions pick values through :class:`Draw`; ``problems`` functions collect reasons
through :class:`Checks`; ``recipe`` functions list :class:`Step` s of boxes and cylinders made
with :func:`box`, :func:`xcyl`, :func:`ycyl` and :func:`zcyl`. Needs numpy only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from csgpt.errors import CsgptError

__all__ = [
    "COUNTERBORES",
    "DIAMETERS",
    "DRILLS",
    "MIN_WALL",
    "OVERSHOOT",
    "THICKNESSES",
    "Box",
    "Checks",
    "Cylinder",
    "Draw",
    "ImpossiblePart",
    "Params",
    "Primitive",
    "Recipe",
    "Step",
    "add",
    "box",
    "check_grid",
    "cut",
    "grid",
    "row",
    "spread",
    "xcyl",
    "ycyl",
    "zcyl",
]

Params = dict[str, Any]
"""A part's parameters: JSON values (numbers in mm, counts, flags, lists of such dicts)."""

MIN_WALL = 1.0
"""Thinnest wall, web or clearance a part may have (mm): between holes, and from a hole to an edge."""

OVERSHOOT = MIN_WALL / 2
"""How far a through cut reaches past the faces it opens (mm): no cut face is coplanar with a face it opens,
and none reaches the next feature, which lies at least :data:`MIN_WALL` away."""

THICKNESSES = (3, 4, 5, 6, 8, 10, 12, 15, 20)
DRILLS = (3, 4, 5, 6, 8, 10, 12, 14, 16, 20)
COUNTERBORES = {3: 6, 4: 8, 5: 10, 6: 11, 8: 15, 10: 18, 12: 20, 14: 24, 16: 26, 20: 33}
"""Counterbore diameter for each drill size (mm), after the usual cap-screw tables, rounded."""
DIAMETERS = (6, 8, 10, 12, 15, 16, 20, 25, 30, 35, 40, 45, 50, 60, 70, 80)


class ImpossiblePart(CsgptError):
    """Parameters that no solid satisfies.

    Attributes:
        family: the family's name.
        params: the parameters refused.
        problems: every reason, one sentence each.
    """

    def __init__(self, family: str, params: Params, problems: Sequence[str]) -> None:
        self.family, self.params, self.problems = family, params, list(problems)
        super().__init__(f"{family}: impossible parameters: " + "; ".join(self.problems))


@dataclass(frozen=True)
class Box:
    """The box ``lo <= p <= hi`` (mm)."""

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]


@dataclass(frozen=True)
class Cylinder:
    """A solid cylinder along ``axis`` (0 x, 1 y, 2 z) from ``start`` to ``end`` on that axis.

    ``center`` gives the axis's position on the other two axes, in increasing order: (y, z) for
    x, (x, z) for y, (x, y) for z.
    """

    axis: int
    center: tuple[float, float]
    r: float
    start: float
    end: float


Primitive = Box | Cylinder


@dataclass(frozen=True)
class Step:
    """Primitives fused onto the part (``add``) or cut out of it, all at once."""

    add: bool
    shapes: tuple[Primitive, ...]


Recipe = tuple[Step, ...]


def add(*shapes: Primitive) -> Step:
    """A step that fuses the shapes onto the part."""
    return Step(True, shapes)


def cut(*shapes: Primitive) -> Step:
    """A step that cuts the shapes out of the part."""
    return Step(False, shapes)


def box(x0: float, y0: float, z0: float, x1: float, y1: float, z1: float) -> Box:
    """The box between two opposite corners."""
    return Box((x0, y0, z0), (x1, y1, z1))


def zcyl(x: float, y: float, d: float, z0: float, z1: float) -> Cylinder:
    """A cylinder along z of diameter ``d`` (designers give diameters; the kernel wants radii)."""
    return Cylinder(2, (x, y), d / 2, z0, z1)


def ycyl(x: float, z: float, d: float, y0: float, y1: float) -> Cylinder:
    """A cylinder along y of diameter ``d``."""
    return Cylinder(1, (x, z), d / 2, y0, y1)


def xcyl(y: float, z: float, d: float, x0: float, x1: float) -> Cylinder:
    """A cylinder along x of diameter ``d``."""
    return Cylinder(0, (y, z), d / 2, x0, x1)


class Draw:
    """Round-millimetre choices from a numpy ``Generator``, returned as plain Python numbers."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng

    def pick(self, values: Sequence[Any]) -> Any:
        """One of ``values``, uniformly."""
        return values[int(self.rng.integers(len(values)))]

    def mm(self, lo: float, hi: float, step: float = 1) -> int:
        """A multiple of ``step`` in ``lo..hi`` (``lo`` when the range is empty)."""
        k = int((hi - lo) // step)
        return int(lo + step * int(self.rng.integers(k + 1))) if k > 0 else int(lo)

    def count(self, lo: int, hi: int, decay: float = 0.6) -> int:
        """An integer in ``lo..hi``, each value ``decay`` times as likely as the one below it."""
        weights = decay ** np.arange(hi - lo + 1)
        return lo + int(self.rng.choice(hi - lo + 1, p=weights / weights.sum()))

    def chance(self, p: float) -> bool:
        """True with probability ``p``."""
        return bool(self.rng.random() < p)

    def subset(self, n: int, k: int) -> list[int]:
        """``k`` distinct integers of ``0..n-1``, in increasing order."""
        return sorted(int(i) for i in self.rng.choice(n, size=min(k, n), replace=False))


class Checks:
    """Collects every problem with a set of parameters, so that all are reported at once."""

    def __init__(self) -> None:
        self.problems: list[str] = []

    def need(self, ok: bool, problem: str) -> None:
        """Record ``problem`` unless ``ok``."""
        if not ok:
            self.problems.append(problem)

    def whole(self, name: str, *values: float) -> None:
        """Positions a drawing would dimension, such as hole centres, must lie on whole millimetres."""
        self.need(all(float(v).is_integer() for v in values), f"{name} must lie on whole millimetres")

    def circle_in(self, name: str, x: float, y: float, d: float, x0: float, y0: float, x1: float, y1: float) -> None:
        """A circle of diameter ``d`` at ``(x, y)`` inside a rectangle, a wall away from its edges."""
        r = d / 2 + MIN_WALL
        self.need(x0 + r <= x <= x1 - r and y0 + r <= y <= y1 - r, f"{name} (diameter {d:g}) does not fit its face")

    def apart(self, name: str, circles: Sequence[tuple[float, float, float]]) -> None:
        """Circles ``(x, y, d)`` a wall apart from one another."""
        for i, (xa, ya, da) in enumerate(circles):
            for xb, yb, db in circles[i + 1 :]:
                if math.hypot(xa - xb, ya - yb) < (da + db) / 2 + MIN_WALL:
                    self.problems.append(f"{name} overlap or leave a wall under {MIN_WALL:g} mm")
                    return

    def positive(self, params: Params, *names: str) -> None:
        """Each named parameter above zero."""
        for name in names:
            self.need(params[name] > 0, f"{name} must be positive")


def row(n: int, pitch: float, centre: float) -> list[float]:
    """``n`` positions ``pitch`` apart, centred on ``centre``."""
    return [centre + (i - (n - 1) / 2) * pitch for i in range(n)]


def grid(p: Params, cx: float, cy: float) -> list[tuple[float, float]]:
    """The centres of a ``rows x cols`` grid at ``pitch_x``, ``pitch_y`` around ``(cx, cy)``."""
    return [(x, y) for y in row(p["rows"], p["pitch_y"], cy) for x in row(p["cols"], p["pitch_x"], cx)]


def check_grid(c: Checks, name: str, p: Params, d: float, x0: float, y0: float, x1: float, y1: float) -> None:
    """A grid of ``rows x cols`` circles of diameter ``d`` in a rectangle, each a wall from the next."""
    c.need(p["rows"] >= 1 and p["cols"] >= 1, f"{name}: rows and cols must be at least 1")
    points = grid(p, (x0 + x1) / 2, (y0 + y1) / 2)
    c.whole(f"{name} centres", *(v for xy in points for v in xy))
    for x, y in points:
        c.circle_in(name, x, y, d, x0, y0, x1, y1)
    c.apart(name, [(x, y, d) for x, y in points])


def spread(n: int, width: float) -> list[float]:
    """``n`` positions spread evenly across ``width``, on whole millimetres when ``width`` is even."""
    return row(n, 2 * (width // (2 * (n + 1))), width / 2)
