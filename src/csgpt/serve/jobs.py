"""A job queue for the server: long work runs in worker threads, never on the event loop.

Each job belongs to a *lane* (loading parts, completing them); a lane has its own worker threads
and a first-in first-out queue, so a slow completion never holds up loading the next part. A job
reports its stage as it goes, and keeps its result (or its error) in memory once it is done.
Finished jobs are forgotten oldest first when more than ``keep`` are held; a job that is queued or
running is never forgotten, and a lane refuses new jobs when ``max_pending`` are waiting.

A job can be cancelled. A queued one is cancelled at once and never runs. A running one cannot be
stopped from outside its thread, so its stage becomes ``cancelling`` and the next time its work
reports a stage, :class:`JobCancelled` is raised inside the work; the job then ends ``cancelled``
and whatever it would have returned is dropped.
"""

from __future__ import annotations

import itertools
import queue
import secrets
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from csgpt.errors import CsgptError

__all__ = ["Job", "JobCancelled", "JobQueue", "QueueFull", "Report", "Status", "progress_reporter"]

Report = Callable[[str, float | None], None]
"""What a job's work calls to say where it is: ``report(stage, fraction_done_or_None)``."""


def progress_reporter(report: Report | None) -> Callable[[Any], None]:
    """A progress callback of completion and edit (a :class:`csgpt.complete.budget.Progress`) that
    passes each report on to a job: its line as the stage, and its fraction of the time spent."""

    def say(progress: Any) -> None:
        if report is not None:
            report(str(progress), progress.fraction)

    return say


Work = Callable[[Report], dict[str, Any]]
"""A job's work: takes a :data:`Report`, returns the result as JSON-ready data."""


Status = Literal["queued", "running", "done", "failed", "cancelled"]
"""Where a job is: waiting, at work, or finished one of three ways."""

FINISHED: tuple[Status, ...] = ("done", "failed", "cancelled")


class QueueFull(CsgptError):
    """A lane has as many jobs waiting as it may hold."""


class JobCancelled(BaseException):
    """Raised inside a job's work, at its next report, once the job is cancelled.

    A ``BaseException``, as :class:`asyncio.CancelledError` is, so that a work's own
    ``except Exception`` does not swallow it.
    """


@dataclass
class Job:
    """One piece of work and what became of it.

    Attributes:
        id: a random hexadecimal id (the only handle a client gets).
        lane: the lane it runs in.
        status: ``queued``, ``running``, ``done``, ``failed`` or ``cancelled``.
        stage: what it is doing now, in a few words (``cancelling`` while a running job winds down).
        fraction: how far it is (0..1), when that is known.
        result: the work's result, once done.
        error: the error message, once failed.
    """

    id: str
    lane: str
    work: Work = field(repr=False)
    ticket: int = 0
    status: Status = "queued"
    stage: str = "queued"
    fraction: float | None = None
    result: dict[str, Any] | None = field(default=None, repr=False)
    error: str | None = None
    created: float = field(default_factory=time.monotonic)
    started: float | None = None
    finished: float | None = None
    cancel_requested: bool = False

    def seconds(self) -> float:
        """Seconds since it was queued, up to when it finished."""
        return (self.finished or time.monotonic()) - self.created


class _Lane:
    def __init__(self, name: str, workers: int) -> None:
        self.name = name
        self.queue: queue.Queue[Job | None] = queue.Queue()
        self.pending = 0
        self.threads = [
            threading.Thread(target=self.serve, name=f"csgpt-{name}-{i}", daemon=True) for i in range(max(1, workers))
        ]
        self.on_job: Callable[[Job], None] = lambda job: None

    def serve(self) -> None:
        while (job := self.queue.get()) is not None:
            if job.status == "queued":  # a job cancelled while it waited is skipped
                self.on_job(job)


class JobQueue:
    """Lanes of worker threads that run jobs in the order they were submitted.

    Args:
        lanes: the lanes and how many worker threads each has.
        keep: most finished jobs held in memory (the oldest are forgotten first).
        max_pending: most jobs one lane may hold queued or running.
    """

    def __init__(self, lanes: Mapping[str, int], keep: int = 256, max_pending: int = 64) -> None:
        if keep < 1 or max_pending < 1:
            raise ValueError("keep and max_pending must be at least 1")
        self.keep, self.max_pending = keep, max_pending
        self._lock = threading.Lock()
        self._jobs: OrderedDict[str, Job] = OrderedDict()
        self._tickets = itertools.count(1)
        self._lanes = {name: _Lane(name, workers) for name, workers in lanes.items()}
        for lane in self._lanes.values():
            lane.on_job = self._run
            for thread in lane.threads:
                thread.start()

    def submit(self, lane: str, work: Work) -> Job:
        """Queue ``work`` in ``lane``; returns its job at once.

        Raises:
            QueueFull: the lane holds ``max_pending`` jobs already.
            KeyError: there is no such lane.
        """
        target = self._lanes[lane]
        with self._lock:
            if target.pending >= self.max_pending:
                raise QueueFull(f"{target.pending} jobs are waiting to {lane} already; try again in a minute")
            job = Job(secrets.token_hex(12), lane, work, next(self._tickets))
            target.pending += 1
            self._jobs[job.id] = job
            self._forget_old()
        target.queue.put(job)
        return job

    def get(self, job_id: str) -> Job | None:
        """The job of that id, or ``None`` when there is none (or it was forgotten)."""
        with self._lock:
            return self._jobs.get(job_id)

    def position(self, job: Job) -> int:
        """How many jobs of its lane run or wait before it (0 once it runs)."""
        if job.status != "queued":
            return 0
        with self._lock:
            return sum(
                1
                for other in self._jobs.values()
                if other.lane == job.lane and other.status in ("queued", "running") and other.ticket < job.ticket
            )

    def cancel(self, job_id: str) -> Job | None:
        """Cancel a job: at once when it waits, at its next report when it runs; a finished job stays as it is.

        Returns:
            The job, or ``None`` when there is none of that id.
        """
        with self._lock:
            job = self._jobs.get(job_id)
            if job is None or job.status in FINISHED:
                return job
            job.cancel_requested = True
            if job.status == "queued":
                self._finish(job, "cancelled")
            else:
                job.stage = "cancelling"
        return job

    def pending(self, lane: str) -> int:
        """Jobs of the lane queued or running."""
        return self._lanes[lane].pending

    def close(self) -> None:
        """Stop the worker threads once the jobs before them are done (they are daemons: exit does not wait)."""
        for lane in self._lanes.values():
            for _ in lane.threads:
                lane.queue.put(None)

    def _run(self, job: Job) -> None:
        def report(stage: str, fraction: float | None = None) -> None:
            with self._lock:
                if job.cancel_requested:
                    raise JobCancelled
                job.stage, job.fraction = stage, fraction

        with self._lock:
            if job.cancel_requested:  # cancelled between leaving the queue and now
                return
            job.status, job.stage, job.started = "running", "starting", time.monotonic()
        result: dict[str, Any] | None = None
        error: str | None = None
        try:
            result = job.work(report)
        except JobCancelled:
            pass
        except CsgptError as e:
            error = str(e)
        except ImportError as e:  # an optional dependency the work needs
            error = f"this server lacks a dependency: {e}"
        except Exception as e:  # the server keeps serving whatever one job does
            error = f"internal error: {type(e).__name__}: {e}"
        with self._lock:
            if job.cancel_requested:
                self._finish(job, "cancelled")
            elif error is not None:
                job.error = error
                self._finish(job, "failed")
            else:
                job.result = result
                self._finish(job, "done")

    def _finish(self, job: Job, status: Status) -> None:
        """Mark a queued or running job finished and free its place in the lane (under the lock)."""
        job.finished = time.monotonic()
        job.status = status
        job.stage = status
        job.fraction = 1.0
        self._lanes[job.lane].pending -= 1
        self._forget_old()

    def _forget_old(self) -> None:
        """Forget the oldest finished jobs while more than ``keep`` are finished (under the lock)."""
        finished = [j for j in self._jobs.values() if j.status in FINISHED]
        for job in finished[: max(0, len(finished) - self.keep)]:
            del self._jobs[job.id]
