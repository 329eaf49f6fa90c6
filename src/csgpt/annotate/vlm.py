"""The paper's annotator: four views of a pair, and its prompt, sent to a vision-language model.

Any OpenAI-compatible chat endpoint will do (``POST {base_url}/chat/completions`` with the image
as a ``data:`` URL): OpenAI itself, or a local vLLM, llama.cpp or Ollama server. The client uses
the standard library alone. Each request is tried again after connection errors, time-outs,
429 and 5xx answers, and answers that are not a usable note, waiting longer each time (with
jitter, and at least as long as a ``Retry-After`` header asks). An endpoint that refuses the
key or the model (401, 403, 404), or that fails :attr:`VlmOptions.give_up_after` requests in a
row, stops the run: nothing could succeed, and every try would cost time.

Answers are kept in a :class:`Cache` keyed by model, prompt and image bytes, so a run started
again asks nothing twice.
"""

from __future__ import annotations

import base64
import hashlib
import json
import os
import random
import re
import threading
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

from csgpt.errors import CsgptError

__all__ = ["PAPER_PROMPT", "Cache", "EndpointError", "RequestFailed", "VlmClient", "VlmOptions", "clean_answer"]

PAPER_PROMPT = (
    "You are shown a part or a set of parts from 4 different angles. Describe the 3D shape of the part(s) "
    "in one or more very short informal notes. Do not mention different views. Keep it insanely short. "
    "Do not write a full sentence."
)
"""The prompt of the paper's Section 3.3, word for word."""

MAX_CHARS = 300
"""The longest note kept; a longer answer is cut at the last separator before this."""

_REFUSAL = re.compile(r"^(i'?m sorry|sorry|i can(no|')t|i am unable|i'm unable|as an ai)\b", re.IGNORECASE)
_BULLET = re.compile(r"^\s*(?:[-*\u2022]|\d+[.)])\s*")


class RequestFailed(CsgptError):
    """A request that failed after all its tries; the row keeps no text."""


class EndpointError(CsgptError):
    """The endpoint cannot serve this run at all (refused key or model, or down): the run stops."""


@dataclass(frozen=True)
class VlmOptions:
    """How to reach the model and how hard to try.

    Attributes:
        base_url: the API root, up to and including ``/v1``.
        model: the model name the endpoint knows.
        api_key_env: environment variable holding the key (no header is sent when it is unset).
        prompt: the text sent with each image (the paper's by default).
        workers: requests in flight at once.
        retries: tries after the first, per request.
        backoff: seconds before the first retry; doubled each time, with jitter.
        max_backoff: the longest wait between tries (seconds).
        timeout: seconds to wait for one answer.
        max_tokens: longest answer asked for.
        give_up_after: failed requests in a row (no success between) after which the run stops.
    """

    base_url: str = "https://api.openai.com/v1"
    model: str = "gpt-4o"
    api_key_env: str = "OPENAI_API_KEY"
    prompt: str = PAPER_PROMPT
    workers: int = 4
    retries: int = 4
    backoff: float = 1.0
    max_backoff: float = 30.0
    timeout: float = 60.0
    max_tokens: int = 60
    give_up_after: int = 8

    def check(self) -> None:
        problems = []
        if not self.base_url.startswith(("http://", "https://")):
            problems.append(f"base URL must start with http:// or https://, not {self.base_url!r}")
        if not self.model:
            problems.append("a model name is needed")
        if self.workers < 1:
            problems.append("workers must be at least 1")
        if self.retries < 0:
            problems.append("retries must not be negative")
        if self.timeout <= 0:
            problems.append("timeout must be positive")
        if self.give_up_after < 1:
            problems.append("give_up_after must be at least 1")
        if problems:
            raise CsgptError("vlm options: " + "; ".join(problems))


def clean_answer(text: str) -> str:
    """The model's answer as a one-line note: bullets, quotes and line breaks turned into ``; ``.

    Raises:
        ValueError: nothing usable is left, or the answer is a refusal.
    """
    notes = []
    for line in text.replace("\r", "\n").split("\n"):
        line = _BULLET.sub("", line).strip().strip("`\"'").strip()
        if line:
            notes.append(" ".join(line.split()))
    note = "; ".join(notes)
    if not note:
        raise ValueError("the answer is empty")
    if _REFUSAL.match(note):
        raise ValueError(f"the answer is a refusal: {note[:60]!r}")
    if len(note) > MAX_CHARS:
        cut = MAX_CHARS
        for sep in ("; ", ", ", " "):  # the last whole note, else the last whole phrase or word
            at = note.rfind(sep, 0, MAX_CHARS + 1)
            if at > MAX_CHARS // 2:
                cut = at
                break
        note = note[:cut].rstrip(",; ")
    return note


class Cache:
    """Answers on disk, one small JSON file per key (written atomically, safe across threads)."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)

    @staticmethod
    def key(model: str, prompt: str, image: bytes) -> str:
        """The key of an answer: the model, the prompt and the image's bytes."""
        digest = hashlib.sha256(image).hexdigest()
        return hashlib.sha256(json.dumps([model, prompt, digest]).encode()).hexdigest()

    def _path(self, key: str) -> Path:
        return self.folder / key[:2] / f"{key}.json"

    def get(self, key: str) -> str | None:
        try:
            text = json.loads(self._path(key).read_text(encoding="utf-8"))["text"]
        except (OSError, ValueError, KeyError, TypeError):
            return None
        return text if isinstance(text, str) and text else None

    def put(self, key: str, text: str, model: str) -> None:
        path = self._path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{threading.get_ident()}.tmp")
        tmp.write_text(json.dumps({"text": text, "model": model}), encoding="utf-8")
        os.replace(tmp, path)


class _Retry(Exception):
    """A try that failed in a way another try may fix."""

    def __init__(self, reason: str, wait: float = 0.0) -> None:
        super().__init__(reason)
        self.reason = reason
        self.wait = wait


class VlmClient:
    """Ask the model for a note on one picture at a time (thread-safe)."""

    def __init__(self, options: VlmOptions, api_key: str | None = None) -> None:
        options.check()
        self.options = options
        self.api_key = os.environ.get(options.api_key_env) if api_key is None else api_key
        self.url = options.base_url.rstrip("/") + "/chat/completions"
        self._lock = threading.Lock()
        self._failures_in_a_row = 0
        self._stopped: str | None = None

    def _body(self, image: bytes) -> bytes:
        data_url = "data:image/png;base64," + base64.b64encode(image).decode()
        content = [{"type": "text", "text": self.options.prompt}, {"type": "image_url", "image_url": {"url": data_url}}]
        return json.dumps(
            {
                "model": self.options.model,
                "messages": [{"role": "user", "content": content}],
                "max_tokens": self.options.max_tokens,
                "temperature": 0.0,
            }
        ).encode()

    def _try(self, body: bytes) -> str:
        headers = {"Content-Type": "application/json"}
        if self.api_key:
            headers["Authorization"] = f"Bearer {self.api_key}"
        request = urllib.request.Request(self.url, data=body, headers=headers, method="POST")
        try:
            with urllib.request.urlopen(request, timeout=self.options.timeout) as response:
                raw = response.read()
        except urllib.error.HTTPError as e:
            detail = e.read(300).decode("utf-8", "replace").strip()
            if e.code in (401, 403, 404):
                raise EndpointError(
                    f"{self.url} answered {e.code} {e.reason}: check --base-url, --model and the key in "
                    f"${self.options.api_key_env} ({detail[:120]})"
                ) from None
            if e.code in (408, 409, 425, 429) or e.code >= 500:
                wait = e.headers.get("Retry-After", "") if e.headers else ""
                raise _Retry(f"HTTP {e.code} {e.reason}", float(wait) if wait.isdigit() else 0.0) from None
            raise RequestFailed(f"HTTP {e.code} {e.reason}: {detail[:120]}") from None
        except OSError as e:  # URLError, time-outs and refused connections are all OSErrors
            reason = getattr(e, "reason", e)
            raise _Retry(f"cannot reach {self.url}: {reason}") from None
        try:
            answer = json.loads(raw)
            text = answer["choices"][0]["message"]["content"]
            if isinstance(text, list):  # content parts
                text = " ".join(p.get("text", "") for p in text if isinstance(p, dict))
            if not isinstance(text, str):
                raise TypeError("content is not text")
            return clean_answer(text)
        except (ValueError, KeyError, IndexError, TypeError) as e:
            raise _Retry(f"the endpoint answered something that is not a usable note ({e})") from None

    def describe(self, image: bytes) -> str:
        """The model's note on a PNG picture.

        Raises:
            RequestFailed: every try failed; the message says why the last one did.
            EndpointError: the endpoint refused the key or model, or is down: stop the run.
        """
        body = self._body(image)
        delay = self.options.backoff
        for attempt in range(self.options.retries + 1):
            if self._stopped:
                raise EndpointError(self._stopped)
            try:
                text = self._try(body)
            except _Retry as e:
                if attempt == self.options.retries:
                    self._failed(e.reason)
                    raise RequestFailed(f"{e.reason} (after {attempt + 1} tries)") from None
                time.sleep(min(self.options.max_backoff, max(e.wait, delay * (0.5 + random.random()))))
                delay *= 2.0
                continue
            except RequestFailed as e:
                self._failed(str(e))
                raise
            except EndpointError as e:
                with self._lock:
                    self._stopped = str(e)
                raise
            with self._lock:
                self._failures_in_a_row = 0
            return text
        raise AssertionError("unreachable")  # pragma: no cover

    def _failed(self, reason: str) -> None:
        with self._lock:
            self._failures_in_a_row += 1
            if self._failures_in_a_row >= self.options.give_up_after and not self._stopped:
                self._stopped = (
                    f"{self._failures_in_a_row} requests in a row failed, the last with: {reason}; "
                    f"is the endpoint {self.options.base_url} up?"
                )

    @property
    def stopped(self) -> str | None:
        """Why the client stopped taking requests, if it did."""
        return self._stopped
