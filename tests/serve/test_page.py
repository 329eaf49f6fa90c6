"""The page in real headless Chromium: open a bundled part, click two faces, complete, see the result.

The clicks are real mouse clicks on the canvas; the page's test hook only says where on the
screen a surface shows. Screenshots go to ``tests/serve/artifacts/`` (git-ignored). The page's
Content-Security-Policy forbids ``eval``, so ``wait_for_function`` is given functions, never
expressions.
"""

from __future__ import annotations

import pytest

from csgpt.serve import create_app
from tests.serve.conftest import artifact

pytestmark = pytest.mark.browser

PART, KEEP, PICKS = "bracket", 1, ["S6", "S1"]
# The shipped model is tiny: it completes parts like its synthetic training parts, such as this one.
REAL_PART, REAL_KEEP, REAL_PICKS = "stud_plate", 3, ["S4", "S7"]
"""The bracket's base plate, its top and its end face (both in the first view): its upright stands on them."""


def open_example(page, url: str, name: str, keep: int) -> None:
    page.goto(url + "/")
    page.wait_for_selector(f"#example option[value={name}]", state="attached")
    page.select_option("#example", name)
    page.fill("#keep", str(keep))
    page.click("#open-example")
    page.wait_for_function("() => window.csgpt.ready", timeout=30_000)


def click_surface(page, name: str) -> None:
    """A real click where the surface shows on the canvas."""
    point = page.evaluate("(name) => window.csgpt.surfaceScreenPoint(name)", name)
    assert point is not None, f"{name} is not in view; visible: {page.evaluate('window.csgpt.visibleSurfaces()')}"
    page.mouse.move(point["x"], point["y"])
    page.mouse.click(point["x"], point["y"])


def pick(page, names) -> None:
    for name in names:
        click_surface(page, name)
    assert page.evaluate("window.csgpt.picked()") == list(names)
    listed = page.locator("#picked li[data-surface]")
    assert [listed.nth(i).get_attribute("data-surface") for i in range(listed.count())] == list(names)


def complete_on_page(page, timeout_ms: int) -> dict:
    """Press Complete and wait for a result or an error; returns both as the page holds them."""
    errors = page.evaluate("window.csgpt.errors.length")
    page.click("#complete")
    page.wait_for_selector("#progress:not([hidden])", timeout=5_000)
    page.wait_for_function(
        "(n) => window.csgpt.result !== null || window.csgpt.errors.length > n", arg=errors, timeout=timeout_ms
    )
    return page.evaluate("({result: window.csgpt.result, errors: window.csgpt.errors})")


def test_pick_two_faces_and_complete(browser, serve, known_completion):
    page = browser.page
    with serve(create_app(model="/nonexistent/model")) as url:
        open_example(page, url, PART, KEEP)
        assert page.evaluate("window.csgpt.surfaceScreenPoint('S5')") is None  # the bottom is out of sight
        pick(page, [*PICKS, "S3"])
        page.click("#picked li[data-surface=S3] button")  # dropped again
        assert page.evaluate("window.csgpt.picked()") == PICKS
        page.fill("#text", "upright with a hole")
        state = complete_on_page(page, 30_000)
        assert state["errors"] == []
        assert state["result"]["passed"] and state["result"]["shown"] == 1
        assert known_completion == [(PICKS, "upright with a hole")]
        checks = page.locator("#checks li")
        assert checks.count() == 5 and page.locator("#checks li.ok").count() == 5
        with page.expect_download() as download:
            page.click("#downloads a:has-text('STEP')")
        assert download.value.suggested_filename.endswith("-completed.step")
        page.screenshot(path=artifact("page-known-completion.png"))
        print(f"screenshot: {artifact('page-known-completion.png')}")
        page.click("#use-result")  # the completed part becomes the next input
        page.wait_for_function("() => window.csgpt.part.endsWith('+ completion')")
        assert "2 cells" in page.inner_text("#part-info") and page.evaluate("window.csgpt.picked()") == []
    assert browser.errors == []
    assert not [m for m in browser.console if "Content Security Policy" in m]  # the page keeps to its policy


def test_an_error_shows_on_the_page_and_the_server_keeps_serving(browser, serve, tmp_path):
    page = browser.page
    hostile = tmp_path / "import_os.py"
    hostile.write_text('import os\nos.system("true")\n')
    with serve(create_app(model="/nonexistent/model")) as url:
        page.goto(url + "/")
        page.wait_for_selector("#example option", state="attached")
        page.set_input_files("#upload", str(hostile))
        page.wait_for_selector("#error:not([hidden])")
        assert "import_os.py:1:1: only 'import openmc' is allowed" in page.inner_text("#error-text")
        open_example(page, url, "flange", 2)  # still serving
        pick(page, ["S3"])
        state = complete_on_page(page, 30_000)  # the model folder is missing: the job fails, the page says so
        assert state["result"] is None and "/nonexistent/model" in state["errors"][-1]
        assert page.is_visible("#error")
        page.screenshot(path=artifact("page-error.png"))
    assert browser.errors == []


def test_the_real_model_completes_a_part_picked_in_the_browser(browser, serve, real_model):
    """End to end: the real completion and model, driven through the page."""
    page = browser.page
    with serve(create_app(model=real_model)) as url:
        open_example(page, url, REAL_PART, REAL_KEEP)
        pick(page, REAL_PICKS)
        page.click("#sampling summary")
        page.fill("#max-new-tokens", "384")  # one or two cells take about a hundred tokens
        state = None
        for seed in range(3):  # a sampled model may miss once; each try is a fresh seed
            page.fill("#seed", str(seed))
            state = complete_on_page(page, 150_000)
            if state["result"] and state["result"]["passed"]:
                break
        page.screenshot(path=artifact("page-real-model.png"))
        print(f"screenshot: {artifact('page-real-model.png')}")
        assert state is not None and state["result"] is not None, state
        assert state["result"]["passed"], page.inner_text("#error-text")
        assert state["result"]["shown"] == state["result"]["outputCells"] >= 1
        assert all(state["result"]["checks"].values())
    assert browser.errors == []


def test_a_running_completion_and_an_opening_part_can_be_cancelled(
    browser, serve, held_completion, monkeypatch, tmp_path
):
    import threading

    import csgpt.serve.api as api_module

    started, release, seen = held_completion
    converting, converted = threading.Event(), threading.Event()

    def slow_step_part(data, name, report):
        report("converting the STEP file with GEOUNED (up to a few minutes)", None)
        converting.set()
        converted.wait(10)
        report("meshing", None)  # where a cancelled conversion stops
        raise AssertionError("a cancelled conversion went on")

    monkeypatch.setattr(api_module, "step_part", slow_step_part)
    page = browser.page
    with serve(create_app(model="/nonexistent/model")) as url:
        open_example(page, url, PART, KEEP)
        pick(page, PICKS)
        page.click("#complete")
        assert started.wait(10)
        page.wait_for_selector("#progress:not([hidden]) #cancel:not([disabled])")
        page.click("#cancel")
        page.wait_for_function("() => document.getElementById('stage').textContent.startsWith('cancelling')")
        release.set()
        page.wait_for_function("() => window.csgpt.cancelled === 1", timeout=10_000)
        assert page.is_hidden("#progress") and page.is_hidden("#error")
        assert page.inner_text("#complete-note") == "The completion was cancelled."
        assert page.is_enabled("#complete") and page.evaluate("window.csgpt.result") is None
        assert seen == [PICKS]

        step = tmp_path / "big.step"
        step.write_bytes(b"ISO-10303-21;\nHEADER;\nENDSEC;\n")
        page.set_input_files("#upload", str(step))
        assert converting.wait(10)
        page.wait_for_selector("#cancel-open:not([hidden])")
        page.click("#cancel-open")
        converted.set()
        page.wait_for_function("() => window.csgpt.cancelled === 2", timeout=10_000)
        assert page.inner_text("#part-info").startswith("opening cancelled; bracket")
        assert page.is_hidden("#cancel-open") and page.is_hidden("#error")
        assert page.evaluate("window.csgpt.part").startswith("bracket")  # the open part stays open
        health = page.evaluate("fetch('/api/health').then((r) => r.json())")
        assert health["pending"] == {"part": 0, "complete": 0, "edit": 0}
    assert browser.errors == []


def test_the_sampling_fields_start_from_the_servers_settings_and_the_time_limit_is_sent(browser, serve, monkeypatch):
    """The page writes no defaults of its own: it shows the server's, and sends what the fields hold."""
    from csgpt.complete.settings import DecodingConfig
    from csgpt.serve import ServeOptions
    from csgpt.serve.completion import Completer
    from tests.serve.conftest import known_outcome

    seen = []

    def complete(self, script, reuse, text, settings, report=None):
        seen.append(settings)
        report("round 1: 5 candidates, 5 growing, 0 cells accepted, 29 s left", 0.03)
        return known_outcome(script, list(reuse), text)

    monkeypatch.setattr(Completer, "complete", complete)
    options = ServeOptions(completion=DecodingConfig(num_candidates=5, time_limit=30.0, seed=3))
    page = browser.page
    with serve(create_app(model="/nonexistent/model", options=options)) as url:
        open_example(page, url, PART, KEEP)
        fields = {f: page.input_value(f"#{f}") for f in ("num-candidates", "time-limit", "seed", "temperature")}
        assert fields == {"num-candidates": "5", "time-limit": "30", "seed": "3", "temperature": "0.8"}
        assert page.get_attribute("#time-limit", "max") == "600"
        assert "seconds the search may take" in (page.get_attribute("#time-limit", "title") or "")
        pick(page, PICKS)
        page.click("#sampling summary")
        page.fill("#time-limit", "12")
        state = complete_on_page(page, 30_000)
        assert state["errors"] == [] and state["result"]["passed"]
    assert seen == [DecodingConfig(num_candidates=5, time_limit=12.0, seed=3)]
    assert browser.errors == []


def test_the_summary_says_what_the_answer_is_and_the_list_how_far_one_reaches_past_the_face_or_was_cut_back(
    browser, serve, monkeypatch
):
    from dataclasses import replace

    from csgpt.serve.completion import Completer
    from tests.serve.conftest import known_outcome

    def complete(self, script, reuse, text, settings, report=None):
        outcome = known_outcome(script, list(reuse), text)
        past = {**outcome.candidates[0], "log_prob": -0.5, "overhang": 10.0}
        cut = {**outcome.candidates[0], "log_prob": -0.7, "overhang": 0.0, "trimmed": 2.5}
        return replace(outcome, candidates=(past, cut, *outcome.candidates), note="upright plate on top")

    monkeypatch.setattr(Completer, "complete", complete)
    page = browser.page
    with serve(create_app(model="/nonexistent/model")) as url:
        open_example(page, url, PART, KEEP)
        pick(page, PICKS)
        state = complete_on_page(page, 30_000)
        assert state["errors"] == [] and state["result"]["passed"]
        listed = page.locator("#candidates li")
        assert (listed.nth(0).text_content() or "").endswith("passed, reaches 10.0 mm past the face")
        assert (listed.nth(1).text_content() or "").endswith("passed, cut back to the face (it reached 2.50 mm past)")
        assert (listed.nth(2).text_content() or "").endswith(": passed")
        assert page.inner_text("#summary").startswith("1 new cell (in colour): upright plate on top; ")
    assert browser.errors == []


def edit_on_page(page, timeout_ms: int) -> dict:
    """Press Edit and wait for the edit's result or an error; returns both as the page holds them."""
    errors = page.evaluate("window.csgpt.errors.length")
    page.click("#edit")
    page.wait_for_function(
        "(n) => window.csgpt.edit !== null || window.csgpt.errors.length > n", arg=errors, timeout=timeout_ms
    )
    return page.evaluate("({edit: window.csgpt.edit, errors: window.csgpt.errors})")


def test_the_shipped_edit_model_edits_a_part_typed_on_the_page_shown_before_and_after(browser, serve, real_edit_model):
    """End to end: an instruction typed on the page, the real edit and edit model, the part after it shown."""
    page = browser.page
    with serve(create_app(model="/nonexistent/model", edit_model=real_edit_model)) as url:
        open_example(page, url, "stud_plate", 7)
        assert page.is_disabled("#edit")  # no instruction yet
        page.fill("#instruction", "remove the cylindrical boss on top at (15, 5, 6)")  # one of its six studs
        page.click("#sampling summary")
        page.fill("#num-candidates", "3")
        page.fill("#time-limit", "5")
        state = None
        for seed in range(3):  # a sampled model may miss once; each try is a fresh seed
            page.fill("#seed", str(seed))
            state = edit_on_page(page, 60_000)
            assert state["edit"] is not None, state["errors"]
            if state["edit"]["passed"]:
                break
            assert state["edit"]["whyNone"] in page.inner_text("#error-text")  # the page says why none passed
        page.locator("#edit-result").scroll_into_view_if_needed()
        page.screenshot(path=artifact("page-edit-after.png"))
        print(f"screenshot: {artifact('page-edit-after.png')}")
        edit = state["edit"]
        assert edit["passed"], page.inner_text("#error-text")
        assert edit["view"] == "after" and edit["shown"] == edit["cells"]["after"] >= 1
        assert page.inner_text("#edit-summary").startswith("Removed")
        assert page.evaluate("window.csgpt.surfaceScreenPoint('S1')") is None  # the edited part is not for picking
        page.check("input[name=edit-view][value=before]")
        assert page.evaluate("[window.csgpt.edit.view, window.csgpt.edit.shown]") == ["before", 7]
        with page.expect_download() as download:
            page.click("#edit-downloads a:has-text('STEP')")
        assert download.value.suggested_filename.endswith("-edited.step")
        page.click("#edit-close")  # back to the part, whose faces can be picked again
        assert page.is_hidden("#edit-result") and page.evaluate("window.csgpt.edit.view") is None
        assert page.evaluate("window.csgpt.visibleSurfaces().length") > 0
    assert browser.errors == []
