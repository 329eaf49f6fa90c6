"""A bound on the work of one check, so that no part the script reader accepts runs for hours.

(The time limit of a whole completion is another matter: :mod:`csgpt.complete.budget`.)

The core's cost is its cross-sections: each integrated volume or patch evaluates many, and each
costs about as much as the circles, bands and lines it holds. A script within the reader's limits
can still ask for hours (a hundred cells, each cut by dozens of cylinders that all cross). So the
checks of a part, or of one cell against those before it, run under a budget of work units (one
cross-section of ``k`` features costs ``1 + k``), and a check that would spend more is refused
with :class:`WorkLimitError`, never left to run. The default budget is over twenty times what
the largest real part here needs (ABC part 00005213, 71 cells: 0.13 million units, 1 s); this
machine spends about 0.1 million units a second.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass

from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import AxisCylinder, Cylinder
from csgpt.errors import GeometryError

__all__ = [
    "MAX_CYLINDERS_PER_CELL",
    "MAX_WORK",
    "WorkLimitError",
    "bounded",
    "check_cylinder_counts",
    "spend",
    "spent",
]

MAX_WORK = 3_000_000
"""Work units the checks of one part may spend (about half a minute of this machine's CPU)."""

MAX_CYLINDERS_PER_CELL = 32
"""Most cylinders one cell may have for the exact checks (real parts here: at most 12)."""


class WorkLimitError(GeometryError):
    """A check that would take more work than its budget allows."""


@dataclass
class _Budget:
    left: int
    total: int
    what: str


_current: ContextVar[_Budget | None] = ContextVar("csgpt_check_budget", default=None)


@contextmanager
def bounded(what: str, units: int = MAX_WORK) -> Iterator[None]:
    """Run the checks inside under a budget of ``units`` (inside another budget, the outer one holds).

    Args:
        what: what is being checked, for the refusal's message ("the part", "cell C3").
        units: the budget.
    """
    if _current.get() is not None:
        yield
        return
    token = _current.set(_Budget(units, units, what))
    try:
        yield
    finally:
        _current.reset(token)


def spend(units: int) -> None:
    """Count work against the budget in force, if any.

    Raises:
        WorkLimitError: the budget is spent.
    """
    budget = _current.get()
    if budget is None:
        return
    budget.left -= units
    if budget.left < 0:
        raise WorkLimitError(
            f"the exact checks of {budget.what} need more than {budget.total:,} units of work: its cells "
            "have too many cylinders crossing one another to check in reasonable time; simplify the part "
            "(fewer cylinders per cell, or cells that do not all overlap)"
        )


def check_cylinder_counts(cells: Sequence[Cell]) -> None:
    """Refuse a part whose cells have more cylinders than the exact checks take.

    Raises:
        WorkLimitError: a cell has more than :data:`MAX_CYLINDERS_PER_CELL` cylinders.
    """
    for i, cell in enumerate(cells):
        count = sum(isinstance(s, (AxisCylinder, Cylinder)) for s in cell.surfaces)
        if count > MAX_CYLINDERS_PER_CELL:
            raise WorkLimitError(
                f"cell C{i + 1} has {count} cylinders; the exact checks take at most {MAX_CYLINDERS_PER_CELL} "
                "per cell: split it into cells with fewer"
            )


def spent() -> int:
    """The units spent so far under the budget in force (0 when none is)."""
    budget = _current.get()
    return 0 if budget is None else budget.total - budget.left
