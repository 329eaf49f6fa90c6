"""Numerical integration for the few volumes and areas that have no closed form here.

Integrands are cross-section areas: smooth between breakpoints, with square-root behaviour
at the ends of a sub-interval (where a cylinder's width opens from zero). The substitution
``t = a + (b - a) (1 - cos(pi s)) / 2`` makes such ends smooth before Gauss-Legendre runs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from functools import cache

import numpy as np

from csgpt.csg import tolerances

__all__ = ["integrate"]


@cache
def _nodes(n: int) -> tuple[tuple[float, float], ...]:
    """Points and weights on ``[0, 1]``, already mapped through the cosine substitution."""
    x, w = np.polynomial.legendre.leggauss(n)
    s = 0.5 * (x + 1.0)
    return tuple(
        (0.5 * (1.0 - math.cos(math.pi * si)), 0.25 * math.pi * wi * math.sin(math.pi * si))
        for si, wi in zip(s.tolist(), w.tolist())
    )


def integrate(f: Callable[[float], float], lo: float, hi: float, breakpoints: Iterable[float] = ()) -> float:
    """The integral of ``f`` over ``[lo, hi]``, split at the breakpoints that fall inside."""
    if not hi > lo:
        return 0.0
    cuts = sorted({lo, hi, *(b for b in breakpoints if lo < b < hi)})
    return sum(_adaptive(f, a, b, _rule(f, a, b), 0) for a, b in zip(cuts, cuts[1:]) if b - a > _SHORTEST)


_SHORTEST = tolerances.LENGTH * 1e-3
_MAX_DEPTH = 10


def _rule(f: Callable[[float], float], a: float, b: float) -> float:
    h = b - a
    return h * sum(w * f(a + h * s) for s, w in _nodes(tolerances.QUADRATURE_NODES))


def _adaptive(f: Callable[[float], float], a: float, b: float, whole: float, depth: int) -> float:
    """Bisect until the two halves agree with the whole: finds kinks no breakpoint announced."""
    m = 0.5 * (a + b)
    left, right = _rule(f, a, m), _rule(f, m, b)
    if (
        depth >= _MAX_DEPTH
        or abs(left + right - whole) <= tolerances.QUADRATURE_RELATIVE * abs(whole) + 1e-3 * tolerances.VOLUME
    ):
        return left + right
    return _adaptive(f, a, m, left, depth + 1) + _adaptive(f, m, b, right, depth + 1)
