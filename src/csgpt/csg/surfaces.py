"""Surfaces: small immutable value objects named and parametrised as in OpenMC.

A surface splits space by the sign of :meth:`evaluate`: ``-S`` is the side where it is
negative (below a plane, inside a cylinder), ``+S`` the side where it is positive. The exact
checks handle the axis-aligned kinds (:class:`AxisPlane`, :class:`AxisCylinder`); the
general :class:`Plane` and :class:`Cylinder` parse and evaluate, and the checks report them
as unsupported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from csgpt.csg import tolerances

__all__ = [
    "axis_plane",
    "AxisCylinder",
    "AxisPlane",
    "Cylinder",
    "Plane",
    "Surface",
    "SURFACE_TYPES",
    "XCylinder",
    "XPlane",
    "YCylinder",
    "YPlane",
    "ZCylinder",
    "ZPlane",
    "coincide",
    "other_axes",
    "parameters",
]

Points = NDArray[np.float64]


def other_axes(axis: int) -> tuple[int, int]:
    """The two axes perpendicular to ``axis``, in increasing order (x=0, y=1, z=2)."""
    return {0: (1, 2), 1: (0, 2), 2: (0, 1)}[axis]


class AxisPlane:
    """A plane perpendicular to a coordinate axis: ``coordinate[axis] = offset``."""

    __slots__ = ()
    axis: ClassVar[int]

    @property
    def offset(self) -> float:
        raise NotImplementedError

    def evaluate(self, points: Points) -> NDArray[np.float64]:
        values: NDArray[np.float64] = np.asarray(points, dtype=float)[..., self.axis] - self.offset
        return values


class AxisCylinder:
    """A circular cylinder whose axis is parallel to a coordinate axis.

    ``center`` holds the centre's coordinates on the two other axes, in increasing axis order.
    """

    __slots__ = ()
    axis: ClassVar[int]
    r: float

    @property
    def center(self) -> tuple[float, float]:
        raise NotImplementedError

    def evaluate(self, points: Points) -> NDArray[np.float64]:
        p = np.asarray(points, dtype=float)
        u, v = other_axes(self.axis)
        cu, cv = self.center
        values: NDArray[np.float64] = (p[..., u] - cu) ** 2 + (p[..., v] - cv) ** 2 - self.r**2
        return values


@dataclass(frozen=True, slots=True)
class XPlane(AxisPlane):
    x0: float = 0.0
    axis: ClassVar[int] = 0

    @property
    def offset(self) -> float:
        return self.x0


@dataclass(frozen=True, slots=True)
class YPlane(AxisPlane):
    y0: float = 0.0
    axis: ClassVar[int] = 1

    @property
    def offset(self) -> float:
        return self.y0


@dataclass(frozen=True, slots=True)
class ZPlane(AxisPlane):
    z0: float = 0.0
    axis: ClassVar[int] = 2

    @property
    def offset(self) -> float:
        return self.z0


def axis_plane(axis: int, offset: float) -> XPlane | YPlane | ZPlane:
    """The plane ``coordinate[axis] = offset``."""
    return (XPlane, YPlane, ZPlane)[axis](offset)


@dataclass(frozen=True, slots=True)
class XCylinder(AxisCylinder):
    y0: float = 0.0
    z0: float = 0.0
    r: float = 1.0
    axis: ClassVar[int] = 0

    @property
    def center(self) -> tuple[float, float]:
        return self.y0, self.z0


@dataclass(frozen=True, slots=True)
class YCylinder(AxisCylinder):
    x0: float = 0.0
    z0: float = 0.0
    r: float = 1.0
    axis: ClassVar[int] = 1

    @property
    def center(self) -> tuple[float, float]:
        return self.x0, self.z0


@dataclass(frozen=True, slots=True)
class ZCylinder(AxisCylinder):
    x0: float = 0.0
    y0: float = 0.0
    r: float = 1.0
    axis: ClassVar[int] = 2

    @property
    def center(self) -> tuple[float, float]:
        return self.x0, self.y0


@dataclass(frozen=True, slots=True)
class Plane:
    """The general plane ``a x + b y + c z = d``."""

    a: float = 1.0
    b: float = 0.0
    c: float = 0.0
    d: float = 0.0

    def evaluate(self, points: Points) -> NDArray[np.float64]:
        p = np.asarray(points, dtype=float)
        values: NDArray[np.float64] = self.a * p[..., 0] + self.b * p[..., 1] + self.c * p[..., 2] - self.d
        return values


@dataclass(frozen=True, slots=True)
class Cylinder:
    """The general cylinder through ``(x0, y0, z0)`` along ``(dx, dy, dz)`` of radius ``r``."""

    x0: float = 0.0
    y0: float = 0.0
    z0: float = 0.0
    r: float = 1.0
    dx: float = 0.0
    dy: float = 0.0
    dz: float = 1.0

    def evaluate(self, points: Points) -> NDArray[np.float64]:
        p = np.asarray(points, dtype=float) - np.array([self.x0, self.y0, self.z0])
        d = np.array([self.dx, self.dy, self.dz])
        d = d / np.linalg.norm(d)
        along: NDArray[np.float64] = p @ d
        squared: NDArray[np.float64] = np.einsum("...i,...i->...", p, p)
        return squared - along**2 - self.r**2


Surface = XPlane | YPlane | ZPlane | XCylinder | YCylinder | ZCylinder | Plane | Cylinder

SURFACE_TYPES: dict[str, type] = {
    cls.__name__: cls for cls in (XPlane, YPlane, ZPlane, XCylinder, YCylinder, ZCylinder, Plane, Cylinder)
}
"""Surface classes by their OpenMC name, in the order the script format lists them."""


def parameters(surface: Surface) -> dict[str, float]:
    """The surface's keyword parameters, in OpenMC's order."""
    return {f.name: getattr(surface, f.name) for f in fields(surface)}


def coincide(a: Surface, b: Surface, tol: float = tolerances.LENGTH) -> bool:
    """Whether two surfaces are the same point set, within ``tol`` on every parameter."""
    if type(a) is not type(b):
        return False
    return all(
        math.isclose(x, y, rel_tol=0.0, abs_tol=tol) for x, y in zip(parameters(a).values(), parameters(b).values())
    )
