"""Load on loopback: 20 completions at once, all answered, none lost, and the server answers meanwhile.

The time limits are not constants: each test first times one completion and a few health checks
on the same server, on this machine, now, and derives its limits from them. A machine busy with
other work is slower for the measurement and the load alike, so the test does not fail because
of it; it still fails when a completion is lost, or when /api/health waits on the completions.
"""

from __future__ import annotations

import statistics
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import httpx
import pytest

from csgpt.examples import EXAMPLES
from csgpt.script import write_script
from csgpt.serve import create_app
from tests.serve.conftest import wait_job

pytestmark = pytest.mark.load

CLIENTS = 20
SLACK = 4.0
"""How much slower than measured a completion may run under load (twenty clients polling it)."""
HEALTH_SLACK = 4.0
"""How many completions' time a health check may take under load: a step of a completion may hold
the interpreter's lock for a while, but a health check that waited for the queue would take twenty."""


@dataclass(frozen=True)
class Limits:
    """The limits of one load test, from what was measured before it.

    Attributes:
        one_completion: seconds one completion took alone, end to end, the server's first (so with
            what it builds once, such as the grammar for the part's size: a measure on the slow side).
        idle_health: seconds /api/health took to answer an idle server (the median of five).
    """

    one_completion: float
    idle_health: float

    @property
    def all_done(self) -> float:
        """Seconds until the last of the completions is done: they run one after another."""
        return CLIENTS * self.one_completion * SLACK + 30.0

    @property
    def health(self) -> float:
        """The longest /api/health may take while the completions run.

        A health check that waited for the completions would take about as long as one or more of
        them; one that does not waits only for the event loop and the threads' turns.
        """
        return max(1.0, HEALTH_SLACK * self.one_completion, 50.0 * self.idle_health)


def measure(url: str, body: dict) -> Limits:
    """Time one completion alone and five health checks of the idle server."""
    with httpx.Client(base_url=url, timeout=600) as client:
        start = time.perf_counter()
        job = wait_job(client, client.post("/api/complete", json={**body, "seed": 1000}).json(), timeout=600)
        seconds = time.perf_counter() - start
        assert job["status"] == "done", job["error"]
        health = []
        for _ in range(5):
            start = time.perf_counter()
            assert client.get("/api/health").status_code == 200
            health.append(time.perf_counter() - start)
    return Limits(seconds, statistics.median(health))


def hammer(url: str, body: dict, limits: Limits) -> tuple[list[dict], list[float]]:
    """CLIENTS clients post a completion at once and poll it to the end; returns their jobs and the
    times /api/health took to answer while they ran."""

    def one_client(i: int) -> dict:
        with httpx.Client(base_url=url, timeout=limits.all_done) as client:
            response = client.post("/api/complete", json={**body, "seed": i})
            assert response.status_code == 202, response.text
            return wait_job(client, response.json(), limits.all_done)

    latencies = []
    with ThreadPoolExecutor(CLIENTS) as pool, httpx.Client(base_url=url, timeout=limits.all_done) as probe:
        futures = [pool.submit(one_client, i) for i in range(CLIENTS)]
        while not all(f.done() for f in futures):
            start = time.perf_counter()
            assert probe.get("/api/health").status_code == 200
            latencies.append(time.perf_counter() - start)
            time.sleep(0.1)
        jobs = [f.result() for f in futures]
    return jobs, latencies


def base_request() -> dict:
    return {"script": write_script(EXAMPLES["bracket"]().cells[:1]), "reuse": ["S6", "S1"]}


def report(limits: Limits, seconds: float, latencies: list[float]) -> str:
    return (
        f"one completion alone {limits.one_completion:.2f} s, idle health {limits.idle_health * 1000:.1f} ms; "
        f"{CLIENTS} at once {seconds:.1f} s (limit {limits.all_done:.0f} s), "
        f"health at most {max(latencies) * 1000:.0f} ms meanwhile (limit {limits.health * 1000:.0f} ms)"
    )


def test_the_limits_follow_the_measurement():
    quick, slow = Limits(0.1, 0.002), Limits(3.0, 0.05)
    assert quick.health == 1.0 and quick.all_done == pytest.approx(38.0)
    assert slow.health == pytest.approx(12.0) and slow.all_done == pytest.approx(270.0)
    assert slow.health < CLIENTS * slow.one_completion / 2  # a health check that waited would fail it


def test_twenty_concurrent_completions_are_all_answered(serve, known_completion):
    with serve(create_app(model="/nonexistent/model")) as url:
        limits = measure(url, base_request())
        start = time.perf_counter()
        jobs, latencies = hammer(url, base_request(), limits)
        seconds = time.perf_counter() - start
    print(report(limits, seconds, latencies))
    assert len({j["id"] for j in jobs}) == CLIENTS
    assert [j["status"] for j in jobs] == ["done"] * CLIENTS
    assert all(j["result"]["passed"] for j in jobs), [
        j["result"]["candidates"] for j in jobs if not j["result"]["passed"]
    ]
    assert len(known_completion) == CLIENTS + 1  # and the one measured alone
    assert max(latencies) < limits.health, report(limits, seconds, latencies)


def test_twenty_concurrent_real_completions_are_all_answered(serve, real_model):
    body = {**base_request(), "num_candidates": 1, "max_new_tokens": 48}
    with serve(create_app(model=real_model)) as url:
        limits = measure(url, body)
        start = time.perf_counter()
        jobs, latencies = hammer(url, body, limits)
        seconds = time.perf_counter() - start
    assert len({j["id"] for j in jobs}) == CLIENTS
    assert [j["status"] for j in jobs] == ["done"] * CLIENTS, [j["error"] for j in jobs]
    passed = sum(j["result"]["passed"] for j in jobs)
    print(f"{passed} of {CLIENTS} passed the checks; {report(limits, seconds, latencies)}")
    assert max(latencies) < limits.health, report(limits, seconds, latencies)
