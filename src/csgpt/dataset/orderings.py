"""Connected orderings of a part's cells, and the paper's four ways to cut them into pairs.

An ordering is connected when every cell after the first touches a cell placed before it (the
paper's "plausible sequences"). For parts of up to :data:`EXACT_LIMIT` cells the orderings are
counted exactly over subsets of placed cells, and drawn uniformly when there are more than the
cap; larger parts draw by growing the ordering from a random frontier cell.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from functools import cache
from typing import Literal, get_args

import numpy as np

__all__ = ["EXACT_LIMIT", "VARIANTS", "Variant", "connected_orderings", "first_ordering", "splits"]

EXACT_LIMIT = 16
Variant = Literal["none", "cut", "order", "cut_order"]
VARIANTS: tuple[Variant, ...] = get_args(Variant)
"""The paper's Table 1: one pair per part; every cut of one ordering; one cut of many orderings; both."""

Ordering = tuple[int, ...]


def _neighbours(n: int, edges: Iterable[tuple[int, int]]) -> list[int]:
    masks = [0] * n
    for i, j in edges:
        masks[i] |= 1 << j
        masks[j] |= 1 << i
    return masks


def first_ordering(n: int, edges: Iterable[tuple[int, int]]) -> Ordering | None:
    """The connected ordering that always places the lowest-numbered cell it may, or None."""
    masks = _neighbours(n, edges)
    placed, order, frontier = 1, [0], masks[0] if n else 0
    while len(order) < n:
        candidates = frontier & ~placed
        if not candidates:
            return None
        nxt = (candidates & -candidates).bit_length() - 1
        order.append(nxt)
        placed |= 1 << nxt
        frontier |= masks[nxt]
    return tuple(order)


def connected_orderings(n: int, edges: Iterable[tuple[int, int]], cap: int, rng: np.random.Generator) -> list[Ordering]:
    """Up to ``cap`` distinct connected orderings: all of them if there are few, else a sample."""
    masks = _neighbours(n, edges)
    full = (1 << n) - 1
    if n == 0 or first_ordering(n, edges) is None:
        return []
    if n <= EXACT_LIMIT:

        @cache
        def completions(placed: int) -> int:
            if placed == full:
                return 1
            return sum(completions(placed | 1 << c) for c in _frontier(placed, masks, n))

        total = sum(completions(1 << c) for c in range(n))
        if total <= cap:
            return sorted(_enumerate(n, masks))
        seen: dict[Ordering, None] = {}
        for _ in range(20 * cap):
            seen[_uniform(n, masks, completions, rng)] = None
            if len(seen) == cap:
                break
        return list(seen)
    seen = {}
    for _ in range(20 * cap):
        seen[_grown(n, masks, rng)] = None
        if len(seen) == cap:
            break
    return list(seen)


def _frontier(placed: int, masks: Sequence[int], n: int) -> list[int]:
    reach = 0
    for i in range(n):
        if placed >> i & 1:
            reach |= masks[i]
    reach &= ~placed
    return [c for c in range(n) if reach >> c & 1]


def _enumerate(n: int, masks: Sequence[int]) -> list[Ordering]:
    out: list[Ordering] = []

    def grow(order: list[int], placed: int) -> None:
        if len(order) == n:
            out.append(tuple(order))
            return
        for c in range(n) if not order else _frontier(placed, masks, n):
            grow([*order, c], placed | 1 << c)

    grow([], 0)
    return out


def _uniform(n: int, masks: Sequence[int], completions: Callable[[int], int], rng: np.random.Generator) -> Ordering:
    count = completions  # each step draws the next cell in proportion to the orderings it leads to
    order: list[int] = []
    placed = 0
    while len(order) < n:
        options = list(range(n)) if not order else _frontier(placed, masks, n)
        weights = np.array([count(placed | 1 << c) for c in options], dtype=float)
        c = options[int(rng.choice(len(options), p=weights / weights.sum()))]
        order.append(c)
        placed |= 1 << c
    return tuple(order)


def _grown(n: int, masks: Sequence[int], rng: np.random.Generator) -> Ordering:
    order = [int(rng.integers(n))]
    placed = 1 << order[0]
    while len(order) < n:
        options = _frontier(placed, masks, n)
        c = options[int(rng.integers(len(options)))]
        order.append(c)
        placed |= 1 << c
    return tuple(order)


def splits(
    variant: Variant, n: int, edges: Iterable[tuple[int, int]], cap: int, rng: np.random.Generator
) -> list[tuple[Ordering, int]]:
    """The (ordering, cut) pairs of one part for a variant; the input is ``ordering[:cut]``."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown variant {variant!r}: choose one of {', '.join(VARIANTS)}")
    edges = list(edges)
    if n < 2:
        return []
    if variant in ("none", "cut"):
        first = first_ordering(n, edges)
        orderings = [first] if first is not None else []
    else:
        orderings = connected_orderings(n, edges, cap, rng)
    if variant in ("none", "order"):
        return [(o, int(rng.integers(1, n))) for o in orderings]
    return [(o, k) for o in orderings for k in range(1, n)]
