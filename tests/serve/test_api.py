"""The server's API through FastAPI's TestClient: opening parts, limits, errors, completions, downloads."""

from __future__ import annotations

import io
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from csgpt.examples import EXAMPLES
from csgpt.script import read_script, write_script
from csgpt.serve import ServeOptions, create_app
from csgpt.serve.parts import UploadLimits
from tests.serve.conftest import wait_job

HOSTILE = Path(__file__).resolve().parents[2] / "examples" / "hostile"


@pytest.fixture
def client():
    with TestClient(create_app(model="/nonexistent/model")) as c:
        yield c


def open_part(client, path: str, **kwargs) -> dict:
    response = client.post(path, **kwargs)
    assert response.status_code == 202, response.text
    job = wait_job(client, response.json())
    assert job["status"] == "done", job["error"]
    return job["result"]


def test_health_and_examples(client):
    health = client.get("/api/health").json()
    assert health["ok"] and health["pending"] == {"part": 0, "complete": 0, "edit": 0}
    listed = client.get("/api/examples").json()
    assert [e["name"] for e in listed] == list(EXAMPLES)
    assert [e["cells"] for e in listed] == [len(build()) for build in EXAMPLES.values()]


def test_an_example_opens_in_canonical_form(client):
    part = open_part(client, "/api/parts/example", json={"name": "manifold"})
    assert part["script"] == write_script(EXAMPLES["manifold"]().cells)
    assert part["cells"] == 3
    names = list(read_script(part["script"]).names)
    assert [s["name"] for s in part["mesh"]["surfaces"]] == names
    assert all(s["shown"] for s in part["mesh"]["surfaces"])
    assert [c["role"] for c in part["mesh"]["cells"]] == ["input"] * 3


def test_the_first_cells_of_an_example(client):
    part = open_part(client, "/api/parts/example", json={"name": "boss_plate", "cells": 1})
    assert part["cells"] == 1 and "first 1 of 2" in part["name"]


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ({"name": "teapot"}, "no example named 'teapot'"),
        ({"name": "boss_plate", "cells": 3}, "keep 1..2"),
        ({"name": "boss_plate", "cells": 0}, "cells"),
    ],
)
def test_bad_example_requests_are_4xx(client, body, message):
    response = client.post("/api/parts/example", json=body)
    assert response.status_code == 422
    assert message in response.json()["error"]


@pytest.mark.parametrize("path", sorted(HOSTILE.glob("*.py")), ids=lambda p: p.name)
def test_a_hostile_script_is_refused_with_the_readers_message_and_never_run(client, path, tmp_path):
    sentinel = tmp_path / "pwned"
    text = path.read_text().replace("/tmp/csgpt-pwned", str(sentinel))
    with pytest.raises(Exception) as refused:
        read_script(text, path.name)
    for response in (
        client.post("/api/parts/script", json={"text": text, "name": path.name}),
        client.post("/api/parts/upload", files={"file": (path.name, text.encode(), "text/x-python")}),
    ):
        assert response.status_code == 422, response.text
        assert response.json()["error"] == str(refused.value)
    assert not sentinel.exists()


def test_an_unbounded_part_is_refused(client):
    text = "import openmc\nS1 = openmc.XPlane(x0=0.0)\nC1 = openmc.Cell(region=+S1)\n"
    response = client.post("/api/parts/script", json={"text": text})
    assert response.status_code == 422
    assert "unbounded" in response.json()["error"]


def test_an_uploaded_script_keeps_its_reuse_and_text_lines_under_canonical_names(client):
    cells = EXAMPLES["boss_plate"]().cells
    text = write_script(cells[:1], reuse=[cells[0].halfspaces[5].surface], text="boss on top")
    part = open_part(client, "/api/parts/upload", files={"file": ("plate.py", text.encode(), "text/x-python")})
    assert part["picked"] == ["S6"] and part["text"] == "boss on top"
    assert part["name"] == "plate.py"


def test_an_uploaded_file_name_is_only_a_label(client):
    text = write_script(EXAMPLES["bracket"]().cells).encode()
    part = open_part(client, "/api/parts/upload", files={"file": ("../../etc/passwd", text, "text/x-python")})
    assert "/" not in part["name"] and ".." not in part["name"]


def test_upload_limits():
    options = ServeOptions(limits=UploadLimits(script_bytes=2_000, step_bytes=5_000))
    with TestClient(create_app(model="/nonexistent", options=options)) as client:
        big_script = "# " + "x" * 3_000 + "\n" + write_script(EXAMPLES["boss_plate"]().cells)
        response = client.post("/api/parts/upload", files={"file": ("big.py", big_script.encode(), "text/plain")})
        assert response.status_code == 413 and "2000 bytes" in response.json()["error"]
        response = client.post("/api/parts/script", json={"text": big_script})
        assert response.status_code == 413
        step = b"ISO-10303-21;\n" + b"x" * 6_000
        response = client.post("/api/parts/upload", files={"file": ("big.step", step, "application/step")})
        assert response.status_code == 413 and "STEP" in response.json()["error"]
        too_big = io.BytesIO(b"ISO-10303-21;\n" + b"x" * 200_000)  # over the whole body's limit
        response = client.post("/api/parts/upload", files={"file": ("huge.step", too_big, "application/step")})
        assert response.status_code == 413
        response = client.post(
            "/api/parts/script", content=b"{" + b" " * 100_000 + b"}", headers={"content-type": "application/json"}
        )
        assert response.status_code == 413
        chunks = (b"x" * 1_000 for _ in range(100))  # no Content-Length: cut off as it comes
        response = client.post("/api/parts/script", content=chunks, headers={"content-type": "application/json"})
        assert response.status_code == 413
        assert client.get("/api/health").json()["ok"]  # and it keeps serving


def test_binary_that_is_neither_step_nor_text_is_refused(client):
    response = client.post("/api/parts/upload", files={"file": ("x.bin", bytes(range(256)) * 4, "application/x")})
    assert response.status_code == 415


@pytest.mark.parametrize(
    "path",
    [
        "/api/jobs/../../etc/passwd",
        "/api/jobs/..%2F..%2Fetc%2Fpasswd",
        "/api/jobs/%2e%2e/%2e%2e/pyproject.toml",
        "/api/jobs/000000000000000000000000/download/../../../../etc/passwd",
        "/api/jobs/000000000000000000000000/download/%2e%2e%2fapp.py",
        "/static/../app.py",
        "/..%2fapp.py",
        "/main.js/../../app.py",
        "/index.html/../../../pyproject.toml",
    ],
)
def test_request_paths_never_reach_the_file_system(client, path):
    response = client.get(path)
    assert response.status_code in (404, 405)
    assert b"import" not in response.content and b"root:" not in response.content


def test_unknown_jobs_are_404(client):
    assert client.get("/api/jobs/000000000000000000000000").status_code == 404
    assert client.get("/api/jobs/not-a-job").status_code == 404
    assert client.get("/api/jobs/000000000000000000000000/download/step").status_code == 404


def test_the_page_says_how_to_build_it_when_it_is_missing(client, monkeypatch, tmp_path):
    from csgpt.serve import page

    monkeypatch.setattr(page, "STATIC", tmp_path)
    response = client.get("/")
    assert response.status_code == 503 and "make web" in response.text
    assert client.get("/main.js").status_code == 404


def test_the_page_is_served_when_built(client):
    from csgpt.serve import page

    if not page.built():
        pytest.skip("the page is not built: run `make web`")
    response = client.get("/")
    assert response.status_code == 200 and "main.js" in response.text
    assert client.get("/main.js").headers["content-type"].startswith("text/javascript")


def plate() -> str:
    return write_script(EXAMPLES["boss_plate"]().cells[:1])


@pytest.mark.parametrize(
    ("body", "status", "message"),
    [
        ({"reuse": ["S9"]}, 422, "S9 are not defined"),
        ({"reuse": []}, 422, "pick at least one surface"),
        ({"reuse": ["S6"], "num_candidates": 1000}, 422, "num_candidates may be 32 at most"),
        ({"reuse": ["S6"], "temperature": -1}, 422, "temperature"),
        ({"reuse": ["S6"], "text": "x" * 1000}, 422, "text"),
    ],
)
def test_bad_completion_requests_are_4xx(client, body, status, message):
    response = client.post("/api/complete", json={"script": plate(), **body})
    assert response.status_code == status
    assert message in response.json()["error"]


def test_a_bad_script_in_a_completion_request_gets_the_readers_message(client):
    response = client.post("/api/complete", json={"script": "import os\n", "reuse": ["S1"]})
    assert response.status_code == 422
    assert response.json()["error"] == "<input>:1:1: only 'import openmc' is allowed"


def test_a_completion_and_its_downloads(client, known_completion):
    response = client.post(
        "/api/complete", json={"script": plate(), "reuse": ["S6"], "text": "  boss\n on top ", "name": "my plate"}
    )
    assert response.status_code == 202
    job = wait_job(client, response.json())
    assert job["status"] == "done", job["error"]
    assert known_completion == [(["S6"], "boss on top")]
    result = job["result"]
    assert result["passed"] and all(result["checks"].values())
    assert result["cells"] == {"input": 1, "output": 1}
    assert [c["role"] for c in result["mesh"]["cells"]] == ["input", "output"]
    assert result["downloads"] == ["script", "step", "stl"]

    script = client.get(f"/api/jobs/{job['id']}/download/script")
    assert script.status_code == 200
    assert 'filename="my_plate-completed.py"' in script.headers["content-disposition"]
    assert read_script(script.text).cells == EXAMPLES["boss_plate"]().cells
    step = client.get(f"/api/jobs/{job['id']}/download/step")
    assert step.status_code == 200 and step.content.startswith(b"ISO-10303-21;")
    stl = client.get(f"/api/jobs/{job['id']}/download/stl")
    assert stl.status_code == 200 and int.from_bytes(stl.content[80:84], "little") > 0
    assert client.get(f"/api/jobs/{job['id']}/download/exe").status_code == 404


def test_a_failed_completion_keeps_its_error_and_the_server_keeps_serving(client):
    response = client.post("/api/complete", json={"script": plate(), "reuse": ["S6"]})
    job = wait_job(client, response.json())
    assert job["status"] == "failed"
    assert "/nonexistent/model" in job["error"]  # the model folder is missing: said so, not a traceback
    assert client.get(f"/api/jobs/{job['id']}/download/step").status_code == 404
    assert open_part(client, "/api/parts/example", json={"name": "flange"})["cells"] == 2


def test_an_uploaded_step_file_is_converted_and_moved_to_the_origin(client, tmp_path):
    from csgpt.cad.export import write_step
    from csgpt.csg.shapes import box
    from tests.helpers import needs_freecad

    needs_freecad()
    step = write_step([box((5, 5, 5), (25, 15, 10))], tmp_path / "block.step").read_bytes()
    part = open_part(client, "/api/parts/upload", files={"file": ("block.step", step, "application/step")})
    assert part["cells"] == 1 and part["name"] == "block.step"
    assert read_script(part["script"]).cells[0].canonical() == box((0, 0, 0), (20, 10, 5)).canonical()
    response = client.post("/api/parts/upload", files={"file": ("bad.step", b"ISO-10303-21;\nHEADER;", "x/y")})
    job = wait_job(client, response.json())
    assert job["status"] == "failed"
    assert job["error"].startswith("bad.step: the STEP file did not convert (unreadable")
    assert "csgpt-serve-" not in job["error"]  # the server's own folders stay its own


BOX = """import openmc
S1 = openmc.XPlane(x0=0.0)
S2 = openmc.XPlane(x0=10.0)
S3 = openmc.YPlane(y0=0.0)
S4 = openmc.YPlane(y0=10.0)
S5 = openmc.ZPlane(z0=0.0)
S6 = openmc.ZPlane(z0=10.0)
C1 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)
"""


@pytest.mark.parametrize(
    ("second_cell", "message"),
    [
        ("C2 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)\n", "cells C1 and C2 overlap (1000 mm^3 shared)"),
        ("C2 = openmc.Cell(region=+S2 & -S1 & +S3 & -S4 & +S5 & -S6)\n", "cell C2 is empty"),
        ("C2 = openmc.Cell(region=+S2 & +S3 & -S4 & +S5 & -S6)\n", "cell C2 is unbounded"),
    ],
    ids=["overlapping", "empty", "unbounded"],
)
def test_an_invalid_input_part_is_refused_at_once_with_what_is_wrong(client, known_completion, second_cell, message):
    text = BOX + second_cell
    for response in (
        client.post("/api/parts/script", json={"text": text, "name": "twin boxes"}),
        client.post("/api/parts/upload", files={"file": ("twin boxes", text.encode(), "text/x-python")}),
        client.post("/api/complete", json={"script": text, "reuse": ["S2"]}),
    ):
        assert response.status_code == 422, response.text
        error = response.json()["error"]
        assert message in error and "not valid" in error
    assert known_completion == []  # nothing was completed
    assert client.get("/api/health").json()["pending"] == {"part": 0, "complete": 0, "edit": 0}


def test_a_valid_part_of_two_touching_cells_is_accepted(client):
    text = BOX + "S7 = openmc.XPlane(x0=20.0)\nC2 = openmc.Cell(region=+S2 & -S7 & +S3 & -S4 & +S5 & -S6)\n"
    assert open_part(client, "/api/parts/script", json={"text": text})["cells"] == 2


def test_a_huge_reuse_name_is_not_sent_back_whole(client):
    huge = "S" + "9" * 1_000_000
    response = client.post("/api/complete", json={"script": plate(), "reuse": [huge, "S6"]})
    assert response.status_code == 422
    error = response.json()["error"]
    assert "are not defined" in error and "1000001 characters" in error
    assert len(response.content) < 500


def test_a_text_is_refused_at_once_when_the_model_takes_none(known_completion):
    from types import SimpleNamespace

    no_text = SimpleNamespace(with_text=False, folder="/models/no-text")
    with TestClient(create_app(model=no_text)) as client:
        assert client.get("/api/health").json()["accepts_text"] is False
        response = client.post("/api/complete", json={"script": plate(), "reuse": ["S6"], "text": "boss on top"})
        assert response.status_code == 422
        assert "trained without texts" in response.json()["error"]
        assert known_completion == []


def test_a_queued_and_a_running_completion_can_be_cancelled(client, held_completion):
    started, release, seen = held_completion
    body = {"script": plate(), "reuse": ["S6"]}
    running = client.post("/api/complete", json=body).json()
    queued = client.post("/api/complete", json=body).json()
    assert started.wait(10)
    answer = client.post(f"/api/jobs/{queued['id']}/cancel")
    assert answer.status_code == 200 and answer.json()["status"] == "cancelled"
    answer = client.post(f"/api/jobs/{running['id']}/cancel")
    assert answer.status_code == 200 and answer.json()["stage"] == "cancelling"
    release.set()
    running, queued = wait_job(client, running), wait_job(client, queued)
    assert running["status"] == queued["status"] == "cancelled"
    assert "result" not in running and running["error"] is None
    assert len(seen) == 1  # the queued one never ran
    assert client.get(f"/api/jobs/{running['id']}/download/script").status_code == 404
    assert client.get("/api/health").json()["pending"]["complete"] == 0
    assert client.post("/api/jobs/000000000000000000000000/cancel").status_code == 404
    assert client.post("/api/jobs/..%2f/cancel").status_code == 404


def test_the_decoding_settings_are_served_for_the_page():
    from csgpt.complete.settings import DecodingConfig

    options = ServeOptions(completion=DecodingConfig(num_candidates=5, time_limit=30.0), max_time_limit=90.0)
    with TestClient(create_app(model="/nonexistent/model", options=options)) as client:
        settings = client.get("/api/settings").json()
    decoding = settings["decoding"]
    assert decoding["num_candidates"]["default"] == 5 and decoding["time_limit"]["default"] == 30.0
    assert decoding["temperature"]["default"] == DecodingConfig().temperature
    assert decoding["time_limit"]["flag"] == "--time-limit" and decoding["time_limit"]["help"]
    assert settings["limits"]["time_limit"] == 90.0 and settings["limits"]["num_candidates"] == 32


def test_a_request_completes_with_the_servers_settings_and_its_own(monkeypatch):
    from csgpt.complete.settings import DecodingConfig
    from csgpt.serve.completion import Completer
    from tests.serve.conftest import known_outcome

    seen = []

    def complete(self, script, reuse, text, settings, report=None):
        seen.append(settings)
        return known_outcome(script, list(reuse), text)

    monkeypatch.setattr(Completer, "complete", complete)
    options = ServeOptions(completion=DecodingConfig(time_limit=30.0))
    with TestClient(create_app(model="/nonexistent/model", options=options)) as client:
        for extra in ({}, {"time_limit": 5, "num_candidates": 2}):
            job = wait_job(
                client, client.post("/api/complete", json={"script": plate(), "reuse": ["S6"], **extra}).json()
            )
            assert job["status"] == "done", job["error"]
        too_long = client.post("/api/complete", json={"script": plate(), "reuse": ["S6"], "time_limit": 601})
        both = client.post(
            "/api/complete", json={"script": plate(), "reuse": ["S6"], "time_limit": 601, "num_candidates": 33}
        )
    assert seen == [DecodingConfig(time_limit=30.0), DecodingConfig(time_limit=5.0, num_candidates=2)]
    assert too_long.status_code == 422 and "time_limit may be 600 s at most" in too_long.json()["error"]
    assert "num_candidates may be 32 at most" in both.json()["error"] and "time_limit" in both.json()["error"]


def boss_plate() -> str:
    return write_script(EXAMPLES["boss_plate"]().cells)


@pytest.fixture
def edit_client(tmp_path):
    """A server whose edit model folder exists (an empty one: loaded only when an edit runs)."""
    with TestClient(create_app(model="/nonexistent/model", edit_model=tmp_path)) as c:
        yield c


def test_an_edit_is_refused_at_once_naming_the_flag_when_the_server_has_no_edit_model(known_edit):
    with TestClient(create_app(model="/nonexistent/model", edit_model="/nonexistent/edit")) as client:
        health = client.get("/api/health").json()
        assert health["can_edit"] is False and health["edit_model"] == "/nonexistent/edit"
        assert client.get("/api/settings").json()["can_edit"] is False
        response = client.post("/api/edit", json={"script": boss_plate(), "instruction": "remove the boss"})
    assert response.status_code == 503
    error = response.json()["error"]
    assert "no edit model" in error and "/nonexistent/edit" in error and "--edit-model DIR" in error
    assert known_edit == []


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ({"instruction": "   "}, "the instruction is blank"),
        ({"instruction": "remove the boss\nand the plate"}, "the instruction must be one line"),
        ({"instruction": "x" * 301}, "instruction: String should have at most 300 characters"),
        ({}, "instruction: Field required"),
        ({"instruction": "remove the boss", "num_candidates": 1000}, "num_candidates may be 32 at most"),
        ({"instruction": "remove the boss", "time_limit": 601}, "time_limit may be 600 s at most"),
        ({"instruction": "remove the boss", "script": "import os\n"}, "<input>:1:1: only 'import openmc' is allowed"),
        (
            {"instruction": "remove the boss", "script": BOX + BOX.splitlines()[-1].replace("C1", "C2") + "\n"},
            "cells C1 and C2 overlap",
        ),
    ],
    ids=["blank", "two-lines", "too-long", "missing", "candidates", "time-limit", "unreadable-script", "invalid-part"],
)
def test_bad_edit_requests_are_4xx(edit_client, known_edit, body, message):
    response = edit_client.post("/api/edit", json={"script": boss_plate(), **body})
    assert response.status_code == 422, response.text
    assert message in response.json()["error"]
    assert known_edit == []


def test_an_edit_and_its_downloads(edit_client, known_edit):
    from csgpt.complete.settings import DecodingConfig
    from csgpt.render.views import INPUT_COLOR, OUTPUT_COLORS

    body = {"script": boss_plate(), "instruction": "  swap the boss for a block ", "name": "my plate"}
    response = edit_client.post("/api/edit", json={**body, "time_limit": 5, "num_candidates": 2})
    assert response.status_code == 202 and response.json()["lane"] == "edit"
    job = wait_job(edit_client, response.json())
    assert job["status"] == "done", job["error"]
    assert known_edit == [("swap the boss for a block", DecodingConfig(time_limit=5.0, num_candidates=2))]
    result = job["result"]
    assert result["kind"] == "edit" and result["passed"] and result["why_none"] is None
    assert result["instruction"] == "swap the boss for a block"
    assert result["removed"] == ["C2"] and result["cells"] == {"before": 2, "after": 2, "added": 1}
    assert result["changed"] == []  # a removal and an added cell, no surface changed
    before, after = result["meshes"]["before"], result["meshes"]["after"]
    assert [(c["role"], c["color"]) for c in before["cells"]] == [("input", list(INPUT_COLOR))] * 2
    assert [(c["role"], c["color"]) for c in after["cells"]] == [
        ("input", list(INPUT_COLOR)),
        ("output", list(OUTPUT_COLORS[0])),
    ]
    assert read_script(result["after_script"]).cells[0] == EXAMPLES["boss_plate"]().cells[0]
    assert result["downloads"] == ["script", "step", "stl"]

    script = edit_client.get(f"/api/jobs/{job['id']}/download/script")
    assert script.status_code == 200
    assert 'filename="my_plate-edited.py"' in script.headers["content-disposition"]
    assert read_script(script.text).cells == read_script(result["after_script"]).cells
    step = edit_client.get(f"/api/jobs/{job['id']}/download/step")
    assert step.status_code == 200 and step.content.startswith(b"ISO-10303-21;")
    assert 'filename="my_plate-edited.step"' in step.headers["content-disposition"]
    stl = edit_client.get(f"/api/jobs/{job['id']}/download/stl")
    assert stl.status_code == 200 and int.from_bytes(stl.content[80:84], "little") > 0


def test_a_failed_edit_keeps_its_error_and_the_server_keeps_serving(edit_client, tmp_path):
    response = edit_client.post("/api/edit", json={"script": boss_plate(), "instruction": "remove the boss"})
    job = wait_job(edit_client, response.json())
    assert job["status"] == "failed"
    assert str(tmp_path) in job["error"]  # the folder holds no model: said so, not a traceback
    assert edit_client.get(f"/api/jobs/{job['id']}/download/step").status_code == 404
    assert open_part(edit_client, "/api/parts/example", json={"name": "flange"})["cells"] == 2


def test_a_queued_and_a_running_edit_can_be_cancelled_and_completions_do_not_wait_for_them(
    edit_client, held_edit, known_completion
):
    started, release, seen = held_edit
    body = {"script": boss_plate(), "instruction": "remove the boss"}
    running = edit_client.post("/api/edit", json=body).json()
    queued = edit_client.post("/api/edit", json=body).json()
    assert started.wait(10)
    status = edit_client.get(f"/api/jobs/{running['id']}").json()
    assert status["stage"] == "choosing the cells to remove: 5 s left" and status["fraction"] == 0.1
    assert edit_client.get("/api/health").json()["pending"]["edit"] == 2
    completion = wait_job(
        edit_client, edit_client.post("/api/complete", json={"script": plate(), "reuse": ["S6"]}).json()
    )
    assert completion["status"] == "done"  # in a lane of its own
    answer = edit_client.post(f"/api/jobs/{queued['id']}/cancel")
    assert answer.status_code == 200 and answer.json()["status"] == "cancelled"
    answer = edit_client.post(f"/api/jobs/{running['id']}/cancel")
    assert answer.status_code == 200 and answer.json()["stage"] == "cancelling"
    release.set()
    running, queued = wait_job(edit_client, running), wait_job(edit_client, queued)
    assert running["status"] == queued["status"] == "cancelled"
    assert "result" not in running and running["error"] is None
    assert len(seen) == 1  # the queued one never ran
    assert edit_client.get(f"/api/jobs/{running['id']}/download/script").status_code == 404
    assert edit_client.get("/api/health").json()["pending"]["edit"] == 0


def test_the_shipped_edit_model_edits_a_part_through_the_api(real_edit_model):
    """The real edit and model: the job ends in the edit asked for, with its meshes, in the part's own frame."""
    from csgpt.csg.aligned import bounding_box
    from csgpt.dataset.canonical import shifted

    # Away from the origin, where the model sees parts: the result comes back in the part's own frame.
    # The pillow block of the edit examples: a part of a family as GEOUNED cuts it, its boss C1.
    pillow = read_script((HOSTILE.parent / "edit" / "pillow_block.py").read_text()).cells
    part = read_script(write_script(shifted(pillow, (50.0, -20.0, 5.0)))).cells
    body = {"script": write_script(part), "instruction": "remove the boss", "num_candidates": 3, "time_limit": 5}
    with TestClient(create_app(model="/nonexistent/model", edit_model=real_edit_model)) as client:
        health = client.get("/api/health").json()
        assert health["can_edit"] and health["edit_model_loaded"]
        for seed in range(3):  # a sampled model may miss once; each try is a fresh seed
            job = wait_job(client, client.post("/api/edit", json={**body, "seed": seed}).json(), timeout=120)
            assert job["status"] == "done", job["error"]
            result = job["result"]
            assert result["kind"] == "edit" and result["instruction"] == "remove the boss"
            assert result["cells"]["before"] == 4 and result["seconds"] is not None
            assert result["meshes"]["before"]["box"][0] == pytest.approx(bounding_box(part)[0], abs=0.01)
            if result["passed"]:
                break
            assert result["why_none"] and result["meshes"]["after"] is None and result["downloads"] == []
    assert result["passed"], result["why_none"]  # removing the pillow block's boss is within the shipped model
    assert result["removed"] == ["C1"]  # the boss; the housing and plinth are kept
    after = read_script(result["after_script"]).cells
    removed = {int(name[1:]) - 1 for name in result["removed"]}
    kept = [cell for i, cell in enumerate(part) if i not in removed]
    assert list(after[: len(kept)]) == kept  # every cell not removed is kept exactly, in the part's frame
    assert result["cells"] == {"before": 4, "after": len(after), "added": len(after) - len(kept)}
    roles = [c["role"] for c in result["meshes"]["after"]["cells"]]
    assert roles == ["input"] * len(kept) + ["output"] * (len(after) - len(kept))
