"""The checks of a whole part: volumes, pairwise overlaps and contacts, connectivity."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from csgpt.csg import tolerances
from csgpt.csg.aligned import Box, align
from csgpt.csg.cells import Cell, Part
from csgpt.csg.contact import boxes_touch, contact_area
from csgpt.csg.volume import cell_volume, is_bounded, overlap_volume
from csgpt.csg.work import MAX_WORK, bounded, check_cylinder_counts

__all__ = ["PartCheck", "check_part", "components", "is_connected"]

Pair = tuple[int, int]


def components(n: int, edges: Iterable[Pair]) -> list[list[int]]:
    """Connected components of the graph on ``0..n-1``, each sorted, in order of their first node."""
    parent = list(range(n))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in edges:
        parent[root(i)] = root(j)
    groups: dict[int, list[int]] = {}
    for i in range(n):
        groups.setdefault(root(i), []).append(i)
    return sorted(groups.values())


@dataclass(frozen=True)
class PartCheck:
    """What the exact checks found in a part; cells are indexed from 0 in part order.

    Attributes:
        volumes: each cell's volume (mm^3, ``inf`` when unbounded).
        bounded: whether each cell has finite volume.
        overlaps: volume shared by each pair of cells that overlap.
        contacts: area of the patch shared by each pair of cells that touch.
        components: groups of cells joined by overlaps or contacts.
    """

    volumes: tuple[float, ...]
    bounded: tuple[bool, ...]
    overlaps: dict[Pair, float]
    contacts: dict[Pair, float]
    components: tuple[tuple[int, ...], ...]

    @property
    def connected(self) -> bool:
        return len(self.components) <= 1

    @property
    def overlap_free(self) -> bool:
        return not self.overlaps

    @property
    def cells_valid(self) -> bool:
        """Every cell is bounded and has positive volume."""
        return all(self.bounded) and all(v > tolerances.VOLUME for v in self.volumes)

    @property
    def valid(self) -> bool:
        return self.connected and self.overlap_free and self.cells_valid


def check_part(part: Part | Sequence[Cell], budget: int = MAX_WORK) -> PartCheck:
    """Run every check on a part, within a budget of work (:mod:`csgpt.csg.work`).

    Pairs of cells are measured only where their boxes meet, found by sweeping the boxes along x
    (sorted by their low end, a pair is a candidate only while the second starts before the
    first ends): a large part of mostly distant cells costs far fewer than n^2 / 2 pairs.

    Raises:
        UnsupportedSurfaceError: a cell has a cylinder along no axis.
        WorkLimitError: a cell has too many cylinders, or the checks would take more than ``budget``.
    """
    cells = tuple(part.cells if isinstance(part, Part) else part)
    check_cylinder_counts(cells)
    with bounded("the part", budget):
        aligned = [align(c) for c in cells]
        volumes = tuple(cell_volume(c) for c in cells)
        bounded_cells = tuple(is_bounded(c) for c in cells)
        overlaps: dict[Pair, float] = {}
        contacts: dict[Pair, float] = {}
        for i, j in _box_pairs([a.box for a in aligned]):
            if not boxes_touch(aligned[i], aligned[j]):
                continue
            shared = overlap_volume(cells[i], cells[j])
            if shared > tolerances.VOLUME:
                overlaps[i, j] = shared
            area = contact_area(cells[i], cells[j])
            if area > tolerances.AREA:
                contacts[i, j] = area
    groups = components(len(cells), list(overlaps) + list(contacts))
    return PartCheck(volumes, bounded_cells, overlaps, contacts, tuple(tuple(g) for g in groups))


def _box_pairs(boxes: Sequence[Box]) -> list[Pair]:
    """The pairs ``(i, j)``, ``i < j``, whose boxes overlap along x (within the length tolerance), in order."""
    order = sorted(range(len(boxes)), key=lambda k: boxes[k][0][0])
    pairs: list[Pair] = []
    for n, i in enumerate(order):
        end = boxes[i][0][1] + tolerances.LENGTH
        for j in order[n + 1 :]:
            if boxes[j][0][0] > end:
                break
            pairs.append((min(i, j), max(i, j)))
    return sorted(pairs)


def is_connected(cells: Sequence[Cell]) -> bool:
    """Whether the cells form one piece (joined by overlaps or by contacts of positive area)."""
    return check_part(cells).connected
