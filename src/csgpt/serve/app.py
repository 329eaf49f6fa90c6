"""The web app of ``csgpt serve``: open a part, pick surfaces, complete it, download the result.

The API, all JSON unless a file is downloaded:

* ``GET /api/health``: whether the server is up, the model loaded, whether a request may carry a
  text, and how many jobs wait;
* ``GET /api/settings``: the decoding settings a completion gets unless it asks for others, their
  help, and the most a request may ask for (the page's fields start from these);
* ``GET /api/examples``: the bundled example parts;
* ``POST /api/parts/example`` ``{"name", "cells"}``, ``POST /api/parts/script`` ``{"text", "name"}``
  and ``POST /api/parts/upload`` (a multipart ``file``: a script or a STEP file): open a part;
  each answers 202 with a job whose result is the part's canonical script and its meshes;
* ``POST /api/complete`` ``{"script", "reuse", "text", ...}``: complete a part within its time
  limit; 202 with a job whose stage says the candidates, their cells and the seconds left, and
  whose result is the completion, its checks and the meshes of input and completion;
* ``GET /api/jobs/{id}``: a job's status, stage and place in the queue, and its result when done;
* ``POST /api/jobs/{id}/cancel``: cancel a job (at once when queued, at its next stage when running);
* ``GET /api/jobs/{id}/download/{script|step|stl}``: the completed part (input and completion) as a file.

Bad input is answered 4xx with ``{"error": message}`` (a script the reader refuses: 422 with the
reader's message and place; a part with an unbounded or empty cell, or overlapping cells: 422
saying which); a job that fails keeps its error for the page to show. The server answers only
to loopback names and the address it listens on, refuses cross-origin requests that change
anything, and sends the usual security headers (:mod:`csgpt.serve.security`); ``/docs`` and
``/openapi.json`` are off unless :attr:`ServeOptions.api_docs` turns them on. Parts are
opened in one lane of worker threads and completions run in another (:mod:`csgpt.serve.jobs`),
so the event loop only ever waits on the network.
"""

from __future__ import annotations

import re
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

from fastapi import FastAPI, File, Form, Request, UploadFile
from fastapi.concurrency import run_in_threadpool
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, Response
from pydantic import BaseModel, Field
from starlette.background import BackgroundTask
from starlette.exceptions import HTTPException

from csgpt.complete.settings import DecodingConfig
from csgpt.errors import CsgptError, ScriptError, abridged
from csgpt.render.views import INPUT_COLOR, OUTPUT_COLORS
from csgpt.script import Script, read_script
from csgpt.script.reuse import undefined_names
from csgpt.serve import page
from csgpt.serve.body_limit import BodyLimit
from csgpt.serve.completion import Completer, CompletionOutcome
from csgpt.serve.downloads import FORMATS, write_download
from csgpt.serve.jobs import Job, JobQueue, QueueFull, Report
from csgpt.serve.mesh import mesh_payload
from csgpt.serve.parts import (
    LoadedPart,
    UploadLimits,
    display_name,
    example_part,
    examples,
    is_step,
    script_part,
    step_part,
)
from csgpt.serve.security import Door

__all__ = ["ServeOptions", "create_app"]

JOB_ID = re.compile(r"[0-9a-f]{24}")
MAX_TEXT = 300
MAX_REUSE = 64
MAX_NAME_SHOWN = 20
"""The most characters of a name that an error message repeats."""


@dataclass(frozen=True)
class ServeOptions:
    """How the server behaves.

    Attributes:
        limits: the largest uploads.
        completion: the sampling settings a request gets unless it asks for others.
        max_candidates: the most candidates a request may ask for.
        max_new_tokens: the most new tokens a request may ask for.
        max_time_limit: the most seconds a request may ask for.
        keep_jobs: finished jobs (and their results) held in memory; the oldest go first.
        max_pending: jobs one lane may hold queued or running before it answers 503.
        hosts: Host names to answer to besides loopback names and the address the server listens
            on (the name ``--host`` gives, when it is a name).
        api_docs: serve the API's documentation at ``/docs`` and its schema at ``/openapi.json``.
    """

    limits: UploadLimits = field(default_factory=UploadLimits)
    completion: DecodingConfig = field(default_factory=DecodingConfig)
    max_candidates: int = 32
    max_new_tokens: int = 2048
    max_time_limit: float = 600.0
    keep_jobs: int = 100
    max_pending: int = 64
    hosts: tuple[str, ...] = ()
    api_docs: bool = False


class ExampleRequest(BaseModel):
    name: str = Field(max_length=100, description="an example of csgpt.examples.EXAMPLES")
    cells: int | None = Field(default=None, ge=1, description="keep only the first cells")


class ScriptRequest(BaseModel):
    text: str = Field(description="a part script in csgpt's format")
    name: str | None = Field(default=None, max_length=200, description="what to call it")


class CompleteRequest(BaseModel):
    script: str = Field(description="the input part's script")
    reuse: list[str] = Field(default_factory=list, max_length=MAX_REUSE, description="surfaces to reuse, S<n>")
    text: str | None = Field(default=None, max_length=MAX_TEXT, description="what to add, in words")
    name: str | None = Field(default=None, max_length=200, description="the part's name, for downloads")
    num_candidates: int | None = Field(default=None, ge=1)
    max_new_tokens: int | None = Field(default=None, ge=1)
    temperature: float | None = Field(default=None, gt=0.0, le=5.0)
    seed: int | None = Field(default=None, ge=0, lt=2**32)
    time_limit: float | None = Field(default=None, gt=0.0, description="seconds the search may take")


def _error(status: int, message: str) -> JSONResponse:
    return JSONResponse({"error": message}, status_code=status)


def _part_result(part: LoadedPart) -> dict[str, Any]:
    cells = part.script.cells
    return {
        "kind": "part",
        "name": part.name,
        "script": part.text,
        "cells": len(cells),
        "picked": list(part.picked),
        "text": part.note,
        "mesh": mesh_payload(cells, part.script.names, len(cells), [INPUT_COLOR] * len(cells)),
    }


def _completion_result(outcome: CompletionOutcome, name: str, reuse: list[str], text: str | None) -> dict[str, Any]:
    inputs = outcome.input.cells
    added = outcome.completion.cells if outcome.completion is not None else ()
    names = outcome.completion.names if outcome.completion is not None else outcome.input.names
    colors = [INPUT_COLOR] * len(inputs) + [OUTPUT_COLORS[k % len(OUTPUT_COLORS)] for k in range(len(added))]
    result: dict[str, Any] = {
        "kind": "completion",
        "name": name,
        "passed": outcome.passed,
        "why_none": outcome.why_none,
        "checks": outcome.checks,
        "candidates": list(outcome.candidates),
        "reuse": reuse,
        "text": text,
        "cells": {"input": len(inputs), "output": len(added)},
        "model": outcome.model,
        "timed_out": outcome.timed_out,
        "seconds": outcome.seconds,
        "completion_script": outcome.completion_script,
        "full_script": outcome.full_script,
        "mesh": mesh_payload((*inputs, *added), names, len(inputs), colors),
        "downloads": list(FORMATS) if outcome.passed else [],
    }
    return result


def create_app(model: object | str | Path | None = None, options: ServeOptions | None = None) -> FastAPI:
    """The app, with its own job queue and model.

    Args:
        model: a model from :func:`csgpt.complete.load_model`, the folder of one, the shipped
            models as :meth:`Completer.load` returns them, or ``None`` for the shipped models; a
            folder or the shipped models load on the first completion. With the shipped models a
            request with a text is completed by the text model, one without by the no-text model.
        options: limits and defaults (:class:`ServeOptions`).
    """
    options = options or ServeOptions()
    completer = Completer(model)
    # Two part workers, so that a slow STEP conversion (in a process of its own) does not hold up the examples.
    jobs = JobQueue({"part": 2, "complete": 1}, keep=options.keep_jobs, max_pending=options.max_pending)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        yield
        jobs.close()

    docs = options.api_docs
    app = FastAPI(
        title="csgpt",
        description=__doc__,
        lifespan=lifespan,
        docs_url="/docs" if docs else None,
        redoc_url="/redoc" if docs else None,
        openapi_url="/openapi.json" if docs else None,
    )
    app.state.jobs, app.state.completer, app.state.options = jobs, completer, options

    @app.exception_handler(CsgptError)
    async def csgpt_error(request: Request, error: CsgptError) -> JSONResponse:
        if isinstance(error, QueueFull):
            return _error(503, str(error))
        return _error(422, str(error))

    @app.exception_handler(HTTPException)
    async def http_error(request: Request, error: HTTPException) -> JSONResponse:
        return _error(error.status_code, str(error.detail))

    @app.exception_handler(RequestValidationError)
    async def invalid(request: Request, error: RequestValidationError) -> JSONResponse:
        problems = "; ".join(f"{'.'.join(str(p) for p in e['loc'][1:]) or 'body'}: {e['msg']}" for e in error.errors())
        return _error(422, f"bad request: {problems}")

    @app.exception_handler(Exception)
    async def internal(request: Request, error: Exception) -> JSONResponse:
        return _error(500, f"internal error: {type(error).__name__}: {error}")

    def submit(lane: str, work: Callable[[Report], dict[str, Any]]) -> JSONResponse:
        job = jobs.submit(lane, work)
        return JSONResponse(_job_json(job, jobs), status_code=202)

    def open_part(load: Callable[[Report], LoadedPart]) -> JSONResponse:
        return submit("part", lambda report: _part_result(load(report)))

    # The page.
    @app.get("/", include_in_schema=False)
    def index() -> Response:
        found = page.asset("index.html")
        if found is None:
            return HTMLResponse(page.MISSING_PAGE.replace("{static}", str(page.STATIC)), status_code=503)
        return Response(found[0], media_type=found[1], headers={"cache-control": "no-cache"})

    @app.get("/favicon.ico", include_in_schema=False)
    def favicon() -> Response:
        return Response(status_code=204)

    for asset_name in page.ASSETS:
        if asset_name != "index.html":
            app.add_api_route(f"/{asset_name}", _asset_route(asset_name), include_in_schema=False)

    # The API.
    @app.get("/api/health")
    def health() -> dict[str, Any]:
        try:
            accepts_text = completer.accepts_text
        except CsgptError:
            accepts_text = None
        return {
            "ok": True,
            "page_built": page.built(),
            "model": completer.source,
            "model_loaded": completer.loaded,
            "accepts_text": accepts_text,
            "pending": {"part": jobs.pending("part"), "complete": jobs.pending("complete")},
        }

    @app.get("/api/settings")
    def settings() -> dict[str, Any]:
        described = DecodingConfig.describe()
        for name, about in described.items():
            about["default"] = getattr(options.completion, name)
        return {
            "decoding": described,
            "limits": {
                "num_candidates": options.max_candidates,
                "max_new_tokens": options.max_new_tokens,
                "time_limit": options.max_time_limit,
                "text": MAX_TEXT,
                "reuse": MAX_REUSE,
            },
        }

    @app.get("/api/examples")
    def list_examples() -> list[dict[str, object]]:
        return examples()

    @app.post("/api/parts/example", status_code=202)
    def open_example(request: ExampleRequest) -> JSONResponse:
        part = example_part(request.name, request.cells)  # a bad name or count is answered at once
        return open_part(lambda report: part)

    @app.post("/api/parts/script", status_code=202)
    def open_script(request: ScriptRequest) -> JSONResponse:
        _check_script_size(request.text, options.limits)
        part = script_part(request.text, display_name(request.name, "script"))
        return open_part(lambda report: part)

    @app.post("/api/parts/upload", status_code=202)
    async def upload(file: Annotated[UploadFile, File()], name: Annotated[str | None, Form()] = None) -> JSONResponse:
        shown = display_name(name or file.filename, "upload")
        limit = max(options.limits.script_bytes, options.limits.step_bytes)
        data = await file.read(limit + 1)
        if is_step(data):
            if len(data) > options.limits.step_bytes:
                return _error(413, f"{shown}: a STEP file may have {options.limits.step_bytes} bytes at most")
            return open_part(lambda report: step_part(data, shown, report))
        if len(data) > options.limits.script_bytes:
            return _error(413, f"{shown}: a script may have {options.limits.script_bytes} bytes at most")
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            return _error(415, f"{shown}: neither a STEP file nor a script in UTF-8")
        part = await run_in_threadpool(script_part, text, shown)
        return open_part(lambda report: part)

    @app.post("/api/complete", status_code=202)
    def complete(request: CompleteRequest) -> JSONResponse:
        _check_script_size(request.script, options.limits)
        part = script_part(request.script, "<input>")
        reuse = _check_reuse(request.reuse, part.script)
        text = _check_text(request.text)
        if text is not None and completer.accepts_text is False:
            raise CsgptError(f"the model ({completer.source}) was trained without texts: leave out the text")
        settings = _settings(request, options)
        name = display_name(request.name, "part")

        def work(report: Report) -> dict[str, Any]:
            outcome = completer.complete(part.text, reuse, text, settings, report)
            report("meshing the completion", None)
            return _completion_result(outcome, name, reuse, text)

        return submit("complete", work)

    @app.get("/api/jobs/{job_id}")
    def job_status(job_id: str) -> JSONResponse:
        job = jobs.get(job_id) if JOB_ID.fullmatch(job_id) else None
        if job is None:
            return _error(404, "no such job: it never was, or its result was dropped to make room")
        return JSONResponse(_job_json(job, jobs, with_result=True))

    @app.post("/api/jobs/{job_id}/cancel")
    def cancel(job_id: str) -> JSONResponse:
        job = jobs.cancel(job_id) if JOB_ID.fullmatch(job_id) else None
        if job is None:
            return _error(404, "no such job: it never was, or its result was dropped to make room")
        return JSONResponse(_job_json(job, jobs))

    @app.get("/api/jobs/{job_id}/download/{fmt}")
    def download(job_id: str, fmt: str) -> Response:
        if fmt not in FORMATS:
            return _error(404, f"no download format {fmt!r}; use one of {', '.join(FORMATS)}")
        job = jobs.get(job_id) if JOB_ID.fullmatch(job_id) else None
        result = job.result if job is not None else None
        if result is None or result.get("kind") != "completion" or not result["passed"]:
            return _error(404, "no completed part for that job: it is not done, found no completion, or was dropped")
        script = result["full_script"]
        cells = read_script(script, "<completed part>").cells
        stem = re.sub(r"[^A-Za-z0-9.-]+", "_", result["name"]).strip("_.") or "part"
        file = write_download(fmt, f"{stem}-completed", script, cells)
        return FileResponse(
            file.path, media_type=file.media_type, filename=file.filename, background=BackgroundTask(file.remove)
        )

    app.add_middleware(BodyLimit, max_bytes=options.limits.step_bytes + 65_536)
    app.add_middleware(Door, hosts=options.hosts)  # outermost: a refused request is never read
    return app


def _asset_route(name: str) -> Any:
    def serve_asset() -> Response:
        found = page.asset(name)
        if found is None:
            return _error(404, f"{name} is not built: run `make web`")
        return Response(found[0], media_type=found[1], headers={"cache-control": "no-cache"})

    return serve_asset


def _job_json(job: Job, jobs: JobQueue, with_result: bool = False) -> dict[str, Any]:
    out: dict[str, Any] = {
        "id": job.id,
        "lane": job.lane,
        "status": job.status,
        "stage": job.stage,
        "fraction": job.fraction,
        "position": jobs.position(job),
        "seconds": round(job.seconds(), 2),
        "error": job.error,
    }
    if with_result and job.status == "done":
        out["result"] = job.result
    return out


def _check_script_size(text: str, limits: UploadLimits) -> None:
    if len(text.encode("utf-8")) > limits.script_bytes:
        raise HTTPException(413, f"a script may have {limits.script_bytes} bytes at most")


def _check_reuse(reuse: list[str], script: Script) -> list[str]:
    if not reuse:
        raise CsgptError("pick at least one surface to build on: a completion reuses surfaces of the part")
    unknown = undefined_names(script, reuse)
    if unknown:
        shown = ", ".join(abridged(name, MAX_NAME_SHOWN) for name in unknown[:5]) + (" ..." if len(unknown) > 5 else "")
        raise ScriptError(f"reuse surfaces {shown} are not defined in the part", 1, 1, "<reuse>")
    return list(dict.fromkeys(reuse))


def _check_text(text: str | None) -> str | None:
    if text is None:
        return None
    one_line = " ".join(text.split())
    return one_line or None


def _settings(request: CompleteRequest, options: ServeOptions) -> DecodingConfig:
    """The request's decoding settings: the server's, with what the request asks for; every problem at once."""
    asked = {
        name: getattr(request, name)
        for name in ("num_candidates", "max_new_tokens", "temperature", "seed", "time_limit")
        if getattr(request, name) is not None
    }
    config = options.completion.with_changes(**asked)
    problems = config.problems(named=str)
    if config.num_candidates > options.max_candidates:
        problems.append(f"num_candidates may be {options.max_candidates} at most")
    if config.max_new_tokens > options.max_new_tokens:
        problems.append(f"max_new_tokens may be {options.max_new_tokens} at most")
    if config.time_limit > options.max_time_limit:
        problems.append(f"time_limit may be {options.max_time_limit:g} s at most")
    if problems:
        raise CsgptError("bad request: " + "; ".join(problems))
    return config
