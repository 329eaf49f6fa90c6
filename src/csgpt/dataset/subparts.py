"""Sub-parts of a large part: connected sets of its cells, drawn with the seed.

A part with more cells than the corpus keeps (MFCAD's up to 75, a large ABC part's 11-94) still holds
many small parts: any set of its cells joined by contact is a part like any other. Each draw picks
a size uniformly in ``min_cells..max_cells``, a first cell uniformly, and then grows the set one
cell at a time, each time taking a cell uniformly among those that touch the set and are not in it
yet. A draw that stops short (its component is smaller than the size) or repeats an earlier set is
drawn again, at most :data:`TRIES` times.

Draw ``k`` uses a generator of its own (the caller's seed and ``k``), so asking for more sub-parts
keeps the first ones: a corpus grown from 8 to 16 sub-parts per part keeps its first 8.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence

import numpy as np

__all__ = ["TRIES", "draw_subparts", "induced_edges"]

TRIES = 50
"""Draws tried for one sub-part before the part is taken to have no more distinct ones."""

Subset = tuple[int, ...]


def _adjacency(n: int, edges: Iterable[tuple[int, int]]) -> list[set[int]]:
    near: list[set[int]] = [set() for _ in range(n)]
    for i, j in edges:
        near[i].add(j)
        near[j].add(i)
    return near


def _grow(near: Sequence[set[int]], size: int, rng: np.random.Generator) -> Subset:
    chosen = [int(rng.integers(len(near)))]
    inside = set(chosen)
    frontier = set(near[chosen[0]])
    while len(chosen) < size and frontier:
        nxt = sorted(frontier)[int(rng.integers(len(frontier)))]
        chosen.append(nxt)
        inside.add(nxt)
        frontier |= near[nxt]
        frontier -= inside
    return tuple(sorted(chosen))


def draw_subparts(
    n: int,
    edges: Iterable[tuple[int, int]],
    count: int,
    min_cells: int,
    max_cells: int,
    rng_of: Callable[[int], np.random.Generator],
) -> list[Subset]:
    """Up to ``count`` distinct connected sets of ``min_cells..max_cells`` of the ``n`` cells.

    Args:
        n: the part's cells.
        edges: the pairs of cells (indices from 0) that touch.
        count: sub-parts wanted.
        min_cells: fewest cells of a sub-part (at least 1).
        max_cells: most cells of a sub-part.
        rng_of: the generator of draw ``k``.

    Returns:
        The sets, each as sorted cell indices, in the order drawn; fewer than ``count`` when
        :data:`TRIES` draws in a row find no new one.

    Raises:
        ValueError: ``min_cells`` is under 1 or above ``max_cells``.
    """
    if not 1 <= min_cells <= max_cells:
        raise ValueError(f"sub-part cells must satisfy 1 <= min_cells <= max_cells, not {min_cells}..{max_cells}")
    if n < min_cells:
        return []
    near = _adjacency(n, edges)
    drawn: list[Subset] = []
    seen: set[Subset] = set()
    for k in range(count):
        rng = rng_of(k)
        for _ in range(TRIES):
            subset = _grow(near, int(rng.integers(min_cells, max_cells + 1)), rng)
            if len(subset) >= min_cells and subset not in seen:
                seen.add(subset)
                drawn.append(subset)
                break
        else:
            break
    return drawn


def induced_edges(subset: Sequence[int], edges: Iterable[tuple[int, int]]) -> list[tuple[int, int]]:
    """The edges among ``subset``, renumbered by position in it (so they index the sub-part's cells)."""
    where = {c: k for k, c in enumerate(subset)}
    return sorted((min(where[i], where[j]), max(where[i], where[j])) for i, j in edges if i in where and j in where)
