"""Load on loopback: 20 completions at once, all answered, none lost, and the server answers meanwhile."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import httpx
import pytest

from csgpt.examples import EXAMPLES
from csgpt.script import write_script
from csgpt.serve import create_app
from tests.serve.conftest import wait_job

pytestmark = pytest.mark.load

CLIENTS = 20


def hammer(url: str, body: dict, timeout: float) -> tuple[list[dict], list[float]]:
    """CLIENTS clients post a completion at once and poll it to the end; returns their jobs and the
    times /api/health took to answer while they ran."""

    def one_client(i: int) -> dict:
        with httpx.Client(base_url=url, timeout=30) as client:
            response = client.post("/api/complete", json={**body, "seed": i})
            assert response.status_code == 202, response.text
            return wait_job(client, response.json(), timeout)

    latencies = []
    with ThreadPoolExecutor(CLIENTS) as pool, httpx.Client(base_url=url, timeout=30) as probe:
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


def test_twenty_concurrent_completions_are_all_answered(serve, known_completion):
    with serve(create_app(model="/nonexistent/model")) as url:
        jobs, latencies = hammer(url, base_request(), timeout=60)
    assert len({j["id"] for j in jobs}) == CLIENTS
    assert [j["status"] for j in jobs] == ["done"] * CLIENTS
    assert all(j["result"]["passed"] for j in jobs)
    assert len(known_completion) == CLIENTS
    assert max(latencies) < 1.0, f"the server took {max(latencies):.2f} s to answer while busy"


def test_twenty_concurrent_real_completions_are_all_answered(serve, real_model):
    body = {**base_request(), "num_candidates": 1, "max_new_tokens": 48}
    start = time.perf_counter()
    with serve(create_app(model=real_model)) as url:
        jobs, latencies = hammer(url, body, timeout=150)
    seconds = time.perf_counter() - start
    assert len({j["id"] for j in jobs}) == CLIENTS
    assert [j["status"] for j in jobs] == ["done"] * CLIENTS, [j["error"] for j in jobs]
    passed = sum(j["result"]["passed"] for j in jobs)
    print(
        f"{CLIENTS} completions in {seconds:.1f} s ({passed} passed the checks); "
        f"health answered in at most {max(latencies) * 1000:.0f} ms meanwhile"
    )
    assert max(latencies) < 2.0
