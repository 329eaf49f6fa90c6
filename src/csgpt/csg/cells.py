"""Half-spaces, cells (intersections of half-spaces) and parts (lists of cells)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from csgpt.csg.surfaces import SURFACE_TYPES, AxisCylinder, AxisPlane, Plane, Points, Surface, parameters

__all__ = ["Cell", "Halfspace", "Part", "Sense"]

Sense = Literal[-1, 1]


@dataclass(frozen=True, slots=True)
class Halfspace:
    """One side of a surface: ``sense=-1`` is OpenMC's ``-S``, ``sense=+1`` its ``+S``."""

    surface: Surface
    sense: Sense

    def contains(self, points: Points) -> NDArray[np.bool_]:
        """Which points lie strictly on this side (points on the surface do not)."""
        return self.sense * self.surface.evaluate(points) > 0

    def __neg__(self) -> Halfspace:
        return Halfspace(self.surface, 1 if self.sense < 0 else -1)


@dataclass(frozen=True, slots=True)
class Cell:
    """The intersection of half-spaces, in the order they are written."""

    halfspaces: tuple[Halfspace, ...]

    def __post_init__(self) -> None:
        if not self.halfspaces:
            raise ValueError("a cell needs at least one half-space")

    def contains(self, points: Points) -> NDArray[np.bool_]:
        """Which points lie strictly inside the cell."""
        p = np.asarray(points, dtype=float)
        inside = np.ones(p.shape[:-1], dtype=bool)
        for h in self.halfspaces:
            inside &= h.contains(p)
        return inside

    def __contains__(self, point: object) -> bool:
        return bool(self.contains(np.asarray(point, dtype=float)))

    def __and__(self, other: Cell) -> Cell:
        """The intersection of two cells, itself a cell."""
        return Cell(self.halfspaces + tuple(h for h in other.halfspaces if h not in self.halfspaces))

    def with_surfaces(self, new: Mapping[Surface, Surface]) -> Cell:
        """The same cell with each surface that ``new`` maps given in place by its image, senses kept."""
        return Cell(tuple(Halfspace(new.get(h.surface, h.surface), h.sense) for h in self.halfspaces))

    @property
    def surfaces(self) -> tuple[Surface, ...]:
        """The distinct surfaces of the cell, in order of first use."""
        return tuple(dict.fromkeys(h.surface for h in self.halfspaces))

    def canonical(self) -> Cell:
        """The same cell with duplicates removed and half-spaces in a fixed order.

        Planes come first (x, y, z), then cylinders (x, y, z), each by parameters, then sense.
        """
        order = list(SURFACE_TYPES)

        def key(h: Halfspace) -> tuple[int, tuple[float, ...], int]:
            return order.index(type(h.surface).__name__), tuple(parameters(h.surface).values()), h.sense

        return Cell(tuple(sorted(set(self.halfspaces), key=key)))

    @property
    def core_supported(self) -> bool:
        """Whether the exact core checks the cell: every surface a plane (tilted ones too) or an
        axis-parallel cylinder. Cells with general cylinders need the CAD kernel."""
        return all(isinstance(s, (AxisPlane, AxisCylinder, Plane)) for s in self.surfaces)


@dataclass(frozen=True, slots=True)
class Part:
    """A solid as a list of cells; the solid is their union."""

    cells: tuple[Cell, ...]

    def contains(self, points: Points) -> NDArray[np.bool_]:
        """Which points lie strictly inside at least one cell."""
        p = np.asarray(points, dtype=float)
        inside = np.zeros(p.shape[:-1], dtype=bool)
        for c in self.cells:
            inside |= c.contains(p)
        return inside

    def cell_index(self, points: Points) -> NDArray[np.int64]:
        """For each point, the index of the first cell that contains it, or -1."""
        p = np.asarray(points, dtype=float)
        index = np.full(p.shape[:-1], -1, dtype=np.int64)
        for i in reversed(range(len(self.cells))):
            index[self.cells[i].contains(p)] = i
        return index

    @property
    def surfaces(self) -> tuple[Surface, ...]:
        """The distinct surfaces of all cells, in order of first use."""
        return tuple(dict.fromkeys(s for c in self.cells for s in c.surfaces))

    def __len__(self) -> int:
        return len(self.cells)
