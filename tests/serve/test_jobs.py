"""The job queue: order, lanes that do not wait on one another, errors, and what it keeps."""

from __future__ import annotations

import contextlib
import threading
import time

import pytest

from csgpt.errors import CsgptError
from csgpt.serve.jobs import JobQueue, QueueFull


def wait(queue: JobQueue, *jobs, timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while any(j.status in ("queued", "running") for j in jobs):
        assert time.monotonic() < deadline, [j.status for j in jobs]
        time.sleep(0.01)


def test_jobs_of_a_lane_run_in_order_and_report_their_stage():
    queue = JobQueue({"a": 1})
    order: list[int] = []
    gate = threading.Event()

    def work(i):
        def run(report):
            report("working", 0.5)
            gate.wait(5)
            order.append(i)
            return {"i": i}

        return run

    jobs = [queue.submit("a", work(i)) for i in range(5)]
    time.sleep(0.05)
    assert jobs[0].stage == "working" and jobs[0].fraction == 0.5
    assert [queue.position(j) for j in jobs] == [0, 1, 2, 3, 4]
    gate.set()
    wait(queue, *jobs)
    assert order == [0, 1, 2, 3, 4]
    assert [j.result for j in jobs] == [{"i": i} for i in range(5)]
    assert all(j.status == "done" and j.stage == "done" for j in jobs)
    queue.close()


def test_a_busy_lane_does_not_hold_up_another():
    queue = JobQueue({"slow": 1, "fast": 1})
    gate = threading.Event()
    slow = queue.submit("slow", lambda report: {"done": gate.wait(5)})
    fast = queue.submit("fast", lambda report: {"ok": True})
    wait(queue, fast)
    assert fast.status == "done" and slow.status == "running"
    gate.set()
    wait(queue, slow)
    queue.close()


def test_a_failing_job_keeps_its_error_and_the_next_one_runs():
    queue = JobQueue({"a": 1})

    def bad(report):
        raise CsgptError("the model folder is missing")

    def broken(report):
        raise ZeroDivisionError("division by zero")

    jobs = [queue.submit("a", bad), queue.submit("a", broken), queue.submit("a", lambda r: {"ok": 1})]
    wait(queue, *jobs)
    assert [j.status for j in jobs] == ["failed", "failed", "done"]
    assert jobs[0].error == "the model folder is missing"
    assert jobs[1].error == "internal error: ZeroDivisionError: division by zero"
    assert queue.pending("a") == 0
    queue.close()


def test_finished_jobs_are_forgotten_oldest_first_but_pending_ones_never():
    queue = JobQueue({"a": 1}, keep=3)
    gate = threading.Event()
    blocker = queue.submit("a", lambda r: {"waited": gate.wait(5)})
    done = []
    for i in range(6):
        done.append(queue.submit("a", lambda r, i=i: {"i": i}))
    assert all(queue.get(j.id) is j for j in [blocker, *done])  # none finished: all kept
    gate.set()
    wait(queue, blocker, *done)
    kept = [j for j in [blocker, *done] if queue.get(j.id) is not None]
    assert kept == done[-3:]
    queue.close()


def test_a_full_lane_refuses_new_jobs():
    queue = JobQueue({"a": 1}, max_pending=2)
    gate = threading.Event()
    first = queue.submit("a", lambda r: {"x": gate.wait(5)})
    second = queue.submit("a", lambda r: {"x": 1})
    with pytest.raises(QueueFull, match="2 jobs are waiting"):
        queue.submit("a", lambda r: {"x": 2})
    gate.set()
    wait(queue, first, second)
    assert queue.submit("a", lambda r: {"x": 3}) is not None
    queue.close()


def test_a_queued_job_cancelled_never_runs_and_frees_its_place():
    queue = JobQueue({"a": 1}, max_pending=2)
    gate = threading.Event()
    ran: list[str] = []
    first = queue.submit("a", lambda r: {"x": gate.wait(5)})
    second = queue.submit("a", lambda r: ran.append("second") or {"x": 1})
    assert queue.cancel(second.id) is second
    assert second.status == "cancelled" and queue.pending("a") == 1
    third = queue.submit("a", lambda r: {"x": 3})  # the cancelled job's place is free again
    assert queue.position(third) == 1
    gate.set()
    wait(queue, first, third)
    assert ran == [] and second.status == "cancelled" and second.result is None
    assert queue.cancel(first.id) is first and first.status == "done"  # a finished job stays as it is
    assert queue.cancel("000000000000000000000000") is None
    assert queue.pending("a") == 0
    queue.close()


def test_a_running_job_is_cancelled_at_its_next_report_even_if_its_work_catches_errors():
    queue = JobQueue({"a": 1})
    started, gate = threading.Event(), threading.Event()
    rounds: list[int] = []

    def work(report):
        for i in range(100):
            with contextlib.suppress(Exception):  # a work that guards its steps must not swallow the cancellation
                report(f"round {i}", None)
            rounds.append(i)
            started.set()
            gate.wait(5)
        return {"rounds": len(rounds)}

    job = queue.submit("a", work)
    assert started.wait(5)
    cancelled = queue.cancel(job.id)
    assert cancelled is job and job.status == "running" and job.stage == "cancelling"
    gate.set()
    wait(queue, job)
    assert job.status == "cancelled" and job.result is None and job.error is None
    assert rounds == [0]
    assert queue.pending("a") == 0
    after = queue.submit("a", lambda r: {"ok": True})  # the lane goes on
    wait(queue, after)
    assert after.status == "done"
    queue.close()
