"""A local stand-in for an OpenAI-compatible chat endpoint, on loopback, for the VLM tests.

It checks each request the way a real endpoint would read it (path, JSON, model, a text part and
a PNG ``data:`` URL) and answers with a note made from the image's hash, unless told to fail:
``fail_first`` 503s for each new image, ``garbage`` bodies, a fixed ``status``, or ``refuse``
images whose hash matches a predicate.
"""

from __future__ import annotations

import base64
import hashlib
import json
import threading
from collections import Counter
from collections.abc import Callable
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


def note_for(image: bytes) -> str:
    return f"note {hashlib.sha256(image).hexdigest()[:8]}"


class FakeEndpoint:
    def __init__(self) -> None:
        self.fail_first = 0
        self.garbage = False
        self.status: int | None = None
        self.refuse: Callable[[bytes], bool] = lambda image: False
        self.answer: Callable[[bytes], str] = lambda image: f"- {note_for(image)}\n"
        self.requests = 0
        self.attempts: Counter[str] = Counter()
        self.prompts: list[str] = []
        self.keys: list[str | None] = []
        self.problems: list[str] = []
        self.lock = threading.Lock()
        endpoint = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: object) -> None:
                pass

            def do_POST(self) -> None:  # noqa: N802 - the standard library's name
                body = self.rfile.read(int(self.headers.get("Content-Length", 0)))
                code, payload = endpoint.handle(self.path, body, self.headers.get("Authorization"))
                self.send_response(code)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(payload)))
                self.end_headers()
                self.wfile.write(payload)

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.thread = threading.Thread(target=self.server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self.server.server_address[1]}/v1"

    def handle(self, path: str, body: bytes, key: str | None) -> tuple[int, bytes]:
        with self.lock:
            self.requests += 1
            self.keys.append(key)
        if path != "/v1/chat/completions":
            return 404, b'{"error": "no such path"}'
        try:
            request = json.loads(body)
            text, image_part = request["messages"][0]["content"]
            url = image_part["image_url"]["url"]
            assert request["model"] and text["type"] == "text" and url.startswith("data:image/png;base64,")
            image = base64.b64decode(url.split(",", 1)[1])
            assert image.startswith(b"\x89PNG")
        except (ValueError, KeyError, AssertionError) as e:
            self.problems.append(repr(e))
            return 400, b'{"error": "bad request"}'
        digest = hashlib.sha256(image).hexdigest()
        with self.lock:
            self.prompts.append(text["text"])
            self.attempts[digest] += 1
            attempt = self.attempts[digest]
        if self.status is not None:
            return self.status, b'{"error": "refused"}'
        if attempt <= self.fail_first:
            return 503, b'{"error": "busy"}'
        if self.refuse(image):
            return 400, b'{"error": "cannot read this image"}'
        if self.garbage:
            return 200, b"<html>surprise</html>"
        answer = {"choices": [{"message": {"role": "assistant", "content": self.answer(image)}}]}
        return 200, json.dumps(answer).encode()

    def __enter__(self) -> FakeEndpoint:
        self.thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.server.shutdown()
        self.server.server_close()
