"""Fixtures for the server's tests: a live server on loopback, headless Chromium, the real models."""

from __future__ import annotations

import os
import socket
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

from csgpt.errors import CsgptError
from csgpt.script import Script
from csgpt.serve.completion import CompletionOutcome
from csgpt.serve.editing import EditOutcome

pytest.importorskip("fastapi", reason="the server needs the serve extra: pip install 'csgpt[serve]'")
pytest.importorskip("OCP", reason="the server meshes parts on the CAD kernel: pip install 'csgpt[cad]'")

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_FLAGS = [  # DESIGN.md: without these, headless Chromium tries the network
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
]
ARTIFACTS = Path(__file__).resolve().parent / "artifacts"
TEST_MODEL = "CSGPT_SERVE_TEST_MODEL"
"""Environment variable naming a model folder for the tests that need a real model (default: the shipped one)."""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


@contextmanager
def live_server(app: Any) -> Iterator[str]:
    """Serve the app with uvicorn in a thread on a free loopback port; yields its base URL."""
    import uvicorn

    port = free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=server.run, name="uvicorn-test", daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        if not thread.is_alive() or time.monotonic() > deadline:
            raise RuntimeError("the test server did not start")
        time.sleep(0.02)
    try:
        yield f"http://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        thread.join(timeout=10)


@pytest.fixture
def serve() -> Callable[[Any], Any]:
    """``with serve(app) as url:`` a live server."""
    return live_server


@pytest.fixture(scope="session")
def real_model() -> Any:
    """The real completion model (the shipped one, or the folder in $CSGPT_SERVE_TEST_MODEL), or a skip."""
    try:
        from csgpt.complete import load_model
    except ImportError as e:
        pytest.skip(f"completion is not installed ({e})")
    from csgpt.errors import CsgptError

    folder = os.environ.get(TEST_MODEL) or None
    try:
        return load_model(folder)
    except CsgptError as e:
        pytest.skip(f"no real model to complete with: {e}")


@pytest.fixture(scope="session")
def real_edit_model() -> Any:
    """The edit model that ships (``src/csgpt/models/edit``), loaded, or a skip."""
    try:
        from csgpt.complete import load_model
        from csgpt.edit import default_edit_model_dir
    except ImportError as e:
        pytest.skip(f"editing is not installed ({e})")
    try:
        return load_model(default_edit_model_dir())
    except CsgptError as e:
        pytest.skip(f"no edit model to edit with: {e}")


@dataclass
class Browser:
    """A Chromium page, the script errors it has raised and the errors its console has shown."""

    page: Any
    errors: list[str] = field(default_factory=list)
    console: list[str] = field(default_factory=list)


@contextmanager
def chromium(profile: Path, extra_flags: tuple[str, ...] = ()) -> Iterator[Browser]:
    """A page of headless Chromium (Debian's, driven by Playwright), or a skip saying what is missing."""
    from csgpt.serve.page import STATIC, built

    if not CHROMIUM.exists():
        pytest.skip(f"{CHROMIUM} is missing: run `make browser` (apt-get install -y chromium)")
    if not built():
        pytest.skip(f"the page is not built in {STATIC}: run `make web`")
    sync_api = pytest.importorskip("playwright.sync_api", reason="the browser tests need playwright (dev extra)")
    with sync_api.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(profile),
            executable_path=str(CHROMIUM),
            headless=True,
            args=[*CHROMIUM_FLAGS, *extra_flags],
            viewport={"width": 1280, "height": 800},
            accept_downloads=True,
        )
        try:
            opened = Browser(context.new_page())
            opened.page.on("pageerror", lambda e: opened.errors.append(str(e)))
            opened.page.on("console", lambda m: opened.console.append(m.text) if m.type == "error" else None)
            yield opened
        finally:
            context.close()


@pytest.fixture
def browser(tmp_path: Path) -> Iterator[Browser]:
    """A page of headless Chromium, or a skip saying what is missing."""
    with chromium(tmp_path / "profile") as opened:
        yield opened


def artifact(name: str) -> Path:
    """A path in the git-ignored artifact folder (created)."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS / name


def known_outcome(script: str | Script, reuse: list[str], text: str | None) -> CompletionOutcome:
    """The true next cell of the bundled example whose first cells the input is, checked for real.

    Stands in for the model in the tests of the page and the API, which are about the server, not
    about how well a model completes.
    """
    from csgpt.complete import judge
    from csgpt.examples import EXAMPLES
    from csgpt.script import read_completion, read_script, write_pair

    part = read_script(script) if isinstance(script, str) else script
    for build in EXAMPLES.values():
        cells = build().cells
        k = len(part.cells)
        if k < len(cells) and cells[:k] == part.cells:
            input_text, output_text = write_pair(cells[:k], cells[k : k + 1], text)
            context = read_script(input_text)
            verdict = judge(output_text, context, [part.names[n] for n in reuse])
            candidate = {
                "passed": verdict.passed,
                "log_prob": -1.0,
                "tokens": 40,
                "problems": list(verdict.problems),
                "overhang": None,
                "trimmed": None,
            }
            if not verdict.passed:
                why = "none of the 1 candidates passed the checks: " + "; ".join(verdict.problems)
                return CompletionOutcome(context, None, None, None, {}, (candidate,), why)
            completion = read_completion(output_text, context)
            full = input_text + output_text
            return CompletionOutcome(context, completion, output_text, full, verdict.checks, (candidate,))
    raise CsgptError("the test completion knows only the first cells of the bundled examples")


@pytest.fixture
def known_completion(monkeypatch: pytest.MonkeyPatch) -> list[tuple[list[str], str | None]]:
    """Make the server complete with :func:`known_outcome`; returns the requests it got (reuse, text)."""
    from csgpt.serve.completion import Completer

    seen: list[tuple[list[str], str | None]] = []

    def complete(self: Completer, script: Any, reuse: Any, text: Any, settings: Any, report: Any = None) -> Any:
        seen.append((list(reuse), text))
        if report is not None:
            report("sampling 1 candidates", None)
        time.sleep(0.05)
        return known_outcome(script, list(reuse), text)

    monkeypatch.setattr(Completer, "complete", complete)
    return seen


@pytest.fixture
def held_completion(monkeypatch: pytest.MonkeyPatch) -> tuple[threading.Event, threading.Event, list[list[str]]]:
    """Completions that wait at their first stage until released; returns (started, release, seen)."""
    from csgpt.serve.completion import Completer

    started, release = threading.Event(), threading.Event()
    seen: list[list[str]] = []

    def complete(self: Completer, script: Any, reuse: Any, text: Any, settings: Any, report: Any = None) -> Any:
        seen.append(list(reuse))
        report("sampling 1 candidates", None)
        started.set()
        release.wait(10)
        report("checking the candidates", None)  # where a cancelled completion stops
        return known_outcome(script, list(reuse), text)

    monkeypatch.setattr(Completer, "complete", complete)
    return started, release, seen


def wait_job(client: Any, job: dict[str, Any], timeout: float = 60.0) -> dict[str, Any]:
    """Poll a job (with a TestClient or an httpx client) until it is done or failed."""
    deadline = time.monotonic() + timeout
    while job["status"] in ("queued", "running"):
        if time.monotonic() > deadline:
            raise TimeoutError(f"job {job['id']} still {job['status']} after {timeout} s")
        time.sleep(0.05)
        job = client.get(f"/api/jobs/{job['id']}").json()
    return job


def known_edit_outcome(script: str | Script, instruction: str) -> EditOutcome:
    """The last cell of the part removed and a box added on top of the part: a sound edit, with no model.

    Stands in for the model in the tests of the API, which are about the server, not about how
    well a model edits.
    """
    from csgpt.csg.aligned import bounding_box
    from csgpt.csg.shapes import box
    from csgpt.script import read_script, write_script

    part = read_script(script) if isinstance(script, str) else script
    kept = part.cells[:-1] if len(part.cells) > 1 else part.cells
    lo, hi = bounding_box(kept)
    added = box((lo[0], lo[1], hi[2]), (lo[0] + 2.0, lo[1] + 2.0, hi[2] + 2.0))
    after = write_script([*kept, added])
    removed = (f"C{len(part.cells)}",) if len(part.cells) > 1 else ()
    candidate = {
        "passed": True,
        "log_prob": -1.0,
        "removes": f"# remove: {' '.join(removed) or 'none'}",
        "problems": [],
    }
    return EditOutcome(instruction, read_script(after), after, len(kept), removed, (candidate,), seconds=0.05)


@pytest.fixture
def known_edit(monkeypatch: pytest.MonkeyPatch) -> list[tuple[str, Any]]:
    """Make the server edit with :func:`known_edit_outcome`; returns the requests it got (instruction, settings)."""
    from csgpt.serve.editing import Editor

    seen: list[tuple[str, Any]] = []

    def edit(self: Editor, script: Any, instruction: str, settings: Any, report: Any = None) -> Any:
        seen.append((instruction, settings))
        if report is not None:
            report("choosing the cells to remove: 5 s left", 0.1)
        return known_edit_outcome(script, instruction)

    monkeypatch.setattr(Editor, "edit", edit)
    return seen


@pytest.fixture
def held_edit(monkeypatch: pytest.MonkeyPatch) -> tuple[threading.Event, threading.Event, list[str]]:
    """Edits that wait at their first stage until released; returns (started, release, seen)."""
    from csgpt.serve.editing import Editor

    started, release = threading.Event(), threading.Event()
    seen: list[str] = []

    def edit(self: Editor, script: Any, instruction: str, settings: Any, report: Any = None) -> Any:
        seen.append(instruction)
        report("choosing the cells to remove: 5 s left", 0.1)
        started.set()
        release.wait(10)
        report("adding cells", None)  # where a cancelled edit stops
        return known_edit_outcome(script, instruction)

    monkeypatch.setattr(Editor, "edit", edit)
    return started, release, seen
