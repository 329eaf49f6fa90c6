"""The VLM client against a local OpenAI-compatible server: prompt, retries, failures, cache."""

import socket

import pytest

from csgpt.annotate.vlm import PAPER_PROMPT, Cache, EndpointError, RequestFailed, VlmClient, VlmOptions, clean_answer
from csgpt.examples import EXAMPLES
from csgpt.render.png import encode_png
from csgpt.render.views import RenderOptions, render
from tests.annotate.server import FakeEndpoint, note_for

FAST = {"backoff": 0.001, "max_backoff": 0.01, "timeout": 5.0}


@pytest.fixture(scope="module")
def image():
    cells = EXAMPLES["boss_plate"]().cells
    return encode_png(render(cells[:1], cells[1:], RenderOptions(size=48, supersample=1)))


@pytest.fixture
def endpoint():
    with FakeEndpoint() as e:
        yield e


def test_the_papers_prompt_with_the_picture(endpoint, image, monkeypatch):
    monkeypatch.setenv("TEST_VLM_KEY", "secret")
    client = VlmClient(VlmOptions(base_url=endpoint.base_url, model="m", api_key_env="TEST_VLM_KEY", **FAST))
    assert client.describe(image) == note_for(image)
    assert endpoint.prompts == [PAPER_PROMPT] and endpoint.keys == ["Bearer secret"] and not endpoint.problems
    assert PAPER_PROMPT.startswith("You are shown a part or a set of parts from 4 different angles.")
    assert PAPER_PROMPT.endswith("Keep it insanely short. Do not write a full sentence.")


def test_no_key_no_header(endpoint, image, monkeypatch):
    monkeypatch.delenv("TEST_VLM_KEY", raising=False)
    VlmClient(VlmOptions(base_url=endpoint.base_url, api_key_env="TEST_VLM_KEY", **FAST)).describe(image)
    assert endpoint.keys == [None]


def test_busy_answers_are_tried_again(endpoint, image):
    endpoint.fail_first = 2
    client = VlmClient(VlmOptions(base_url=endpoint.base_url, retries=3, **FAST))
    assert client.describe(image) == note_for(image) and endpoint.requests == 3


def test_garbage_fails_after_its_tries(endpoint, image):
    endpoint.garbage = True
    client = VlmClient(VlmOptions(base_url=endpoint.base_url, retries=2, **FAST))
    with pytest.raises(RequestFailed, match="not a usable note.*after 3 tries"):
        client.describe(image)
    assert endpoint.requests == 3


@pytest.mark.parametrize("status", [401, 403, 404])
def test_a_refused_key_or_model_stops_at_once(endpoint, image, status):
    endpoint.status = status
    client = VlmClient(VlmOptions(base_url=endpoint.base_url, retries=5, **FAST))
    with pytest.raises(EndpointError, match=str(status)):
        client.describe(image)
    with pytest.raises(EndpointError):
        client.describe(image)
    assert endpoint.requests == 1 and client.stopped


def test_a_bad_request_fails_without_retries(endpoint, image):
    endpoint.refuse = lambda image: True
    client = VlmClient(VlmOptions(base_url=endpoint.base_url, retries=5, **FAST))
    with pytest.raises(RequestFailed, match="HTTP 400"):
        client.describe(image)
    assert endpoint.requests == 1


def test_a_down_endpoint_fails_then_stops_the_run(image):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # closed again when the block ends: nothing listens there
    client = VlmClient(VlmOptions(base_url=f"http://127.0.0.1:{port}/v1", retries=1, give_up_after=2, **FAST))
    with pytest.raises(RequestFailed, match="cannot reach"):
        client.describe(image)
    with pytest.raises(RequestFailed):
        client.describe(image)
    with pytest.raises(EndpointError, match="2 requests in a row failed"):
        client.describe(image)


@pytest.mark.parametrize(
    ("answer", "note"),
    [
        ("plate with 2 holes", "plate with 2 holes"),
        ('"cylindrical boss on top"', "cylindrical boss on top"),
        ("- plate\n- 2 holes\n\n", "plate; 2 holes"),
        ("1. stepped shaft\n2) three diameters", "stepped shaft; three diameters"),
        ("  L   bracket \r\n", "L bracket"),
    ],
)
def test_answers_become_one_line(answer, note):
    assert clean_answer(answer) == note


@pytest.mark.parametrize("answer", ["", "  \n ", "I'm sorry, I can't help with that.", "Sorry, no."])
def test_empty_answers_and_refusals_are_not_notes(answer):
    with pytest.raises(ValueError):
        clean_answer(answer)


def test_long_answers_are_cut_at_a_separator():
    note = clean_answer("; ".join(["plate with holes"] * 40))
    assert len(note) <= 300 and note.endswith("plate with holes")


def test_cache_keys_and_files(tmp_path, image):
    cache = Cache(tmp_path / "cache")
    key = Cache.key("m", PAPER_PROMPT, image)
    assert key != Cache.key("m2", PAPER_PROMPT, image) != Cache.key("m", "other", image)
    assert key != Cache.key("m", PAPER_PROMPT, image + b"\0")
    assert cache.get(key) is None
    cache.put(key, "plate", "m")
    assert cache.get(key) == "plate"
    next((tmp_path / "cache").rglob("*.json")).write_text("{broken")
    assert cache.get(key) is None


def test_options_are_checked():
    from csgpt.errors import CsgptError

    with pytest.raises(CsgptError, match="base URL.*workers"):
        VlmClient(VlmOptions(base_url="localhost:8000", workers=0))
