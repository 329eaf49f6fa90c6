"""Which model completes a request: without ``--model`` the shipped pair, as ``csgpt complete`` uses them.

A request with a text goes to the shipped text model, one without to the no-text model, whether
the server loaded them at start (as ``csgpt serve`` does) or loads them on the first completion.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest
from fastapi.testclient import TestClient

from csgpt.examples import EXAMPLES
from csgpt.script import write_script
from csgpt.serve import create_app
from csgpt.serve.completion import Completer, ShippedModels
from tests.serve.conftest import free_port, wait_job

REQUEST = {
    "script": write_script(EXAMPLES["boss_plate"]().cells[:1]),
    "reuse": ["S6"],
    "num_candidates": 1,
    "max_new_tokens": 64,
}


@pytest.fixture(scope="module")
def shipped() -> ShippedModels:
    pytest.importorskip("torch", reason="completion needs the train and complete extras")
    from csgpt.complete import default_model_dir

    if not (default_model_dir(True).is_dir() and default_model_dir(False).is_dir()):
        pytest.skip("this installation ships no text and no-text models")
    loaded = Completer().load()
    assert isinstance(loaded, ShippedModels)
    return loaded


def model_of(client, body: dict) -> str:
    response = client.post("/api/complete", json=body)
    assert response.status_code == 202, response.text
    job = wait_job(client, response.json(), timeout=300)
    assert job["status"] == "done", job["error"]
    return Path(job["result"]["model"]).name


@pytest.mark.parametrize("at_start", [True, False], ids=["loaded-at-start", "loaded-on-first-use"])
def test_the_default_server_completes_a_text_with_the_shipped_text_model(shipped, at_start):
    with TestClient(create_app(shipped if at_start else None)) as client:
        health = client.get("/api/health").json()
        assert health["accepts_text"] is True and health["model"] == "the shipped models"
        assert health["model_loaded"] is at_start
        assert model_of(client, {**REQUEST, "text": "boss on top"}) == "text"
        assert model_of(client, REQUEST) == "no-text"


def test_csgpt_serve_without_a_model_accepts_texts(shipped, tmp_path):
    """The command itself: started without --model, it says it takes texts and completes one."""
    port = free_port()
    log = (tmp_path / "serve.log").open("w")
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    server = subprocess.Popen(
        [sys.executable, "-m", "csgpt", "serve", "--port", str(port)], stdout=log, stderr=subprocess.STDOUT, env=env
    )
    try:
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=30) as client:
            deadline = time.monotonic() + 180
            while True:
                assert server.poll() is None, (tmp_path / "serve.log").read_text()
                assert time.monotonic() < deadline, "csgpt serve did not start in 180 s"
                try:
                    health = client.get("/api/health").json()
                    break
                except httpx.TransportError:
                    time.sleep(0.2)
            assert health["accepts_text"] is True
            assert model_of(client, {**REQUEST, "text": "boss on top"}) == "text"
    finally:
        server.terminate()
        server.wait(timeout=30)
        log.close()


def test_the_server_cuts_a_part_too_long_for_the_model_to_fit_and_answers_with_the_whole(shipped):
    from tests.complete.test_complete import _row_of_blocks

    cells = _row_of_blocks()  # 1,556 tokens as a prompt: the model reads 1,024
    script = write_script(cells, reuse=(cells[-1].halfspaces[1].surface,))
    reuse = script.splitlines()[0].removeprefix("# reuse:").split()
    with TestClient(create_app(shipped)) as client:
        response = client.post("/api/complete", json={"script": script, "reuse": reuse, "time_limit": 5})
        assert response.status_code == 202, response.text
        job = wait_job(client, response.json(), timeout=120)
    assert job["status"] == "done", job["error"]  # uncut, it fails: the prompt leaves no room for a cell
    result = job["result"]
    assert result["cells"]["input"] == 45  # the whole row is shown, not the cells prompted
    if result["passed"]:
        from csgpt.script import read_script

        part = read_script(result["full_script"])
        assert part.cells[:45] == tuple(cells) and len(part.cells) == 45 + result["cells"]["output"]
