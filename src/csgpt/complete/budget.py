"""The time budget of one completion, and the progress it reports while it spends it.

A :class:`Deadline` starts when the search starts (the input read and checked, the model loaded)
and is looked at between decoding steps, so that sampling stops within a step of it; what is
left of the search after that (going back to each candidate's last sound cell, checking the
candidates) takes well under a second. :class:`Progress` is what the search reports: its stage,
the candidates, the cells they have accepted and the seconds left.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

__all__ = ["Deadline", "Progress", "ProgressCallback"]


class Deadline:
    """A time limit that starts when it is made.

    Args:
        seconds: how long it lasts.
        clock: the clock it reads (seconds, monotonic).
    """

    def __init__(self, seconds: float, clock: Callable[[], float] = time.monotonic) -> None:
        self.seconds, self.clock = seconds, clock
        self.start = clock()

    @property
    def elapsed(self) -> float:
        return self.clock() - self.start

    @property
    def left(self) -> float:
        """Seconds left (0 once it has passed)."""
        return max(0.0, self.seconds - self.elapsed)

    @property
    def expired(self) -> bool:
        return self.elapsed >= self.seconds


@dataclass(frozen=True)
class Progress:
    """Where a completion stands: its stage and, while it samples, its candidates and time left.

    Attributes:
        stage: what it does now ("reading the input", "round 3", "checking the candidates").
        candidates: candidates in the search (None before sampling).
        growing: those still being written.
        ended: those that ended, having passed every check of their cells.
        cells: cells accepted over every candidate, as they stand.
        seconds_left: seconds left of the time limit (None before sampling).
        time_limit: the time limit in seconds (None before sampling).
    """

    stage: str
    candidates: int | None = None
    growing: int | None = None
    ended: int | None = None
    cells: int | None = None
    seconds_left: float | None = None
    time_limit: float | None = None

    @property
    def fraction(self) -> float | None:
        """How much of the time limit is spent (0..1), when known."""
        if self.seconds_left is None or not self.time_limit:
            return None
        return min(1.0, max(0.0, 1.0 - self.seconds_left / self.time_limit))

    def __str__(self) -> str:
        parts = [self.stage]
        if self.candidates is not None:
            counts = f"{self.candidates} candidates"
            if self.growing is not None:
                counts += f", {self.growing} growing"
            if self.ended:
                counts += f", {self.ended} ended"
            parts.append(counts)
        if self.cells is not None:
            parts.append(f"{self.cells} cells accepted")
        if self.seconds_left is not None:
            parts.append(f"{self.seconds_left:.0f} s left")
        return parts[0] + (": " + ", ".join(parts[1:]) if len(parts) > 1 else "")


ProgressCallback = Callable[[Progress], None]
"""What a completion calls with its :class:`Progress` (``str(progress)`` is a line to show)."""
