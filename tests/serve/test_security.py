"""The server's door: Host names (DNS rebinding), cross-origin changes, security headers, no public docs.

The browser tests play the attacks in real Chromium: a name that resolves to loopback, and a page
of another origin that uploads a part to the server.
"""

from __future__ import annotations

import httpx
import pytest
from fastapi.testclient import TestClient

from csgpt.examples import EXAMPLES
from csgpt.script import write_script
from csgpt.serve import ServeOptions, create_app
from csgpt.serve.security import host_allowed, split_host
from tests.serve.conftest import chromium

SCRIPT = write_script(EXAMPLES["boss_plate"]().cells)
HUGE = "x" * 9999


@pytest.fixture
def client():
    with TestClient(create_app(model="/nonexistent/model")) as c:
        yield c


@pytest.mark.parametrize(
    "host",
    ["localhost", "localhost:8000", "LOCALHOST:8000", "a.localhost:8000", "127.0.0.1:8000", "127.1.2.3", "[::1]:80"],
)
def test_loopback_host_names_are_answered(client, host):
    response = client.get("/api/health", headers={"host": host})
    assert response.status_code == 200, response.text


@pytest.mark.parametrize(
    "host",
    ["evil.example", "evil.example:8000", "localhost.evil.example", "127.0.0.1.nip.io", "", "[::1", "a:b:c", HUGE],
)
def test_other_host_names_are_refused(client, host):
    for response in (
        client.get("/api/health", headers={"host": host}),
        client.get("/", headers={"host": host}),
        client.post("/api/parts/script", json={"text": SCRIPT}, headers={"host": host}),
    ):
        assert response.status_code == 400
        error = response.json()["error"]
        assert "answers only to localhost" in error
        assert len(error) < 300  # a huge Host is not sent back whole


def test_the_names_given_to_the_server_are_answered():
    options = ServeOptions(hosts=("parts.lan",))
    with TestClient(create_app(model="/nonexistent", options=options)) as client:
        assert client.get("/api/health", headers={"host": "parts.lan:8000"}).status_code == 200
        assert client.get("/api/health", headers={"host": "other.lan:8000"}).status_code == 400


def test_host_rules():
    assert split_host("[::1]:8000") == ("::1", 8000) and split_host("Example:80") == ("example", 80)
    assert split_host("a:b") is None and split_host("[::1]x") is None and split_host("") is None
    assert host_allowed("10.0.0.5", "10.0.0.5") and not host_allowed("10.0.0.6", "10.0.0.5")
    assert host_allowed("192.168.1.5", "0.0.0.0") and host_allowed("fe80::1", "::")  # any address: bare IPs
    assert not host_allowed("evil.example", "0.0.0.0")  # but never a name that rebinding could point here


def test_the_live_server_answers_to_its_own_address_only(serve):
    with serve(create_app(model="/nonexistent/model")) as url, httpx.Client(base_url=url) as client:
        assert client.get("/api/health").status_code == 200  # Host: 127.0.0.1:<port>
        port = url.rsplit(":", 1)[1]
        assert client.get("/api/health", headers={"host": f"localhost:{port}"}).status_code == 200
        refused = client.get("/api/health", headers={"host": f"evil.example:{port}"})
        assert refused.status_code == 400 and "evil.example" in refused.json()["error"]


def state_changing_requests(client) -> dict[str, object]:
    """Each way to change something on the server, as a function of the extra headers."""
    return {
        "script": lambda h: client.post("/api/parts/script", json={"text": SCRIPT}, headers=h),
        "example": lambda h: client.post("/api/parts/example", json={"name": "flange"}, headers=h),
        "upload": lambda h: client.post(
            "/api/parts/upload", files={"file": ("part.py", SCRIPT.encode(), "text/x-python")}, headers=h
        ),
        "complete": lambda h: client.post("/api/complete", json={"script": SCRIPT, "reuse": ["S1"]}, headers=h),
        "cancel": lambda h: client.post("/api/jobs/000000000000000000000000/cancel", headers=h),
    }


@pytest.mark.parametrize(
    "headers",
    [
        {"origin": "https://evil.example"},
        {"origin": "http://testserver:8080"},  # another port is another origin
        {"origin": "https://testserver"},  # and another scheme
        {"origin": "null"},  # a sandboxed frame or a file: page
        {"sec-fetch-site": "cross-site"},
        {"sec-fetch-site": "same-site"},
    ],
    ids=lambda h: "-".join(h.values()),
)
def test_cross_origin_requests_that_change_state_are_refused(client, headers):
    for name, send in state_changing_requests(client).items():
        response = send(headers)
        assert response.status_code == 403, (name, response.text)
        assert "only the page this server serves" in response.json()["error"]
    assert client.get("/api/health").json()["pending"] == {"part": 0, "complete": 0, "edit": 0}


@pytest.mark.parametrize(
    "headers",
    [{}, {"origin": "http://testserver"}, {"origin": "http://TESTSERVER:80"}, {"sec-fetch-site": "same-origin"}],
    ids=["no-origin", "same-origin", "same-origin-default-port", "fetch-same-origin"],
)
def test_same_origin_and_non_browser_requests_pass(client, headers):
    assert state_changing_requests(client)["script"](headers).status_code == 202
    assert state_changing_requests(client)["cancel"](headers).status_code == 404  # no such job: let in, then answered


def test_reading_is_not_refused_for_another_origin(client):
    assert client.get("/api/health", headers={"origin": "https://evil.example"}).status_code == 200


@pytest.mark.parametrize(
    ("method", "path"),
    [("GET", "/"), ("GET", "/api/health"), ("GET", "/api/jobs/000000000000000000000000"), ("GET", "/main.js")],
)
def test_every_answer_carries_the_security_headers(client, method, path):
    response = client.request(method, path)
    check_headers(response)


def test_refusals_carry_the_security_headers_too(client):
    check_headers(client.get("/api/health", headers={"host": "evil.example"}))
    check_headers(client.post("/api/parts/script", json={"text": SCRIPT}, headers={"origin": "https://evil.example"}))
    check_headers(client.post("/api/parts/script", content=b"x" * 30_000_000, headers={"content-type": "text/plain"}))


def check_headers(response) -> None:
    assert response.headers["x-content-type-options"] == "nosniff"
    assert response.headers["x-frame-options"] == "DENY"
    assert "frame-ancestors 'none'" in response.headers["content-security-policy"]
    assert response.headers["referrer-policy"] == "no-referrer"


def test_the_api_docs_are_off_unless_asked_for(client):
    for path in ("/docs", "/redoc", "/openapi.json"):
        assert client.get(path).status_code == 404
    with TestClient(create_app(model="/nonexistent", options=ServeOptions(api_docs=True))) as documented:
        assert documented.get("/openapi.json").json()["info"]["title"] == "csgpt"
        assert documented.get("/docs").status_code == 200


@pytest.mark.browser
def test_dns_rebinding_in_a_real_browser_is_refused(serve, tmp_path):
    """Chromium resolves evil.example to loopback, as a rebinding attack makes it do, and gets nothing."""
    with serve(create_app(model="/nonexistent/model")) as url:
        port = url.rsplit(":", 1)[1]
        with chromium(tmp_path / "profile", ("--host-resolver-rules=MAP evil.example 127.0.0.1",)) as browser:
            page = browser.page
            good = page.goto(f"http://localhost:{port}/api/health")
            assert good is not None and good.status == 200
            bad = page.goto(f"http://evil.example:{port}/api/health")
            assert bad is not None and bad.status == 400
            assert "answers only to localhost" in page.inner_text("body")
            assert '"ok"' not in page.inner_text("body")


ATTACKER_PAGE = """<!doctype html><html><body>
<form id="form" method="post" enctype="multipart/form-data" action="{target}/api/parts/upload">
<input id="file" type="file" name="file"></form>
<script>
window.sent = null;
const form = new FormData();
form.append("file", new Blob([{script!r}], {{type: "text/x-python"}}), "part.py");
fetch("{target}/api/parts/upload", {{method: "POST", body: form, mode: "no-cors"}})
  .then(() => {{ window.sent = "answered"; }}, () => {{ window.sent = "failed"; }});
</script></body></html>"""


@pytest.mark.browser
def test_a_page_of_another_origin_cannot_upload_a_part(serve, tmp_path, monkeypatch):
    """A page the user visits posts a part to the server, by fetch and by a form: no part is opened."""
    from fastapi import FastAPI
    from fastapi.responses import HTMLResponse

    import csgpt.serve.api as api_module

    opened: list[str] = []
    read = api_module.script_part
    monkeypatch.setattr(api_module, "script_part", lambda text, name="script": opened.append(name) or read(text, name))

    with serve(create_app(model="/nonexistent/model")) as target:
        attacker = FastAPI()
        attacker.get("/")(lambda: HTMLResponse(ATTACKER_PAGE.format(target=target, script=SCRIPT)))
        part = tmp_path / "part.py"
        part.write_text(SCRIPT)
        with serve(attacker) as evil, chromium(tmp_path / "profile") as browser:
            page = browser.page
            page.goto(evil.replace("127.0.0.1", "localhost") + "/")  # another site, not only another port
            page.wait_for_function("window.sent !== null", timeout=10_000)
            page.set_input_files("#file", str(part))
            with page.expect_navigation():
                page.evaluate("document.getElementById('form').submit()")
            assert "only the page this server serves" in page.inner_text("body")
            assert opened == []
            # The server's own page may: the same upload from its origin opens the part.
            page.goto(target + "/api/health")
            status = page.evaluate(
                """async (script) => {
                    const form = new FormData();
                    form.append("file", new Blob([script]), "part.py");
                    return (await fetch("/api/parts/upload", {method: "POST", body: form})).status;
                }""",
                SCRIPT,
            )
            assert status == 202 and opened == ["part.py"]
