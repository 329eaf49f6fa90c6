"""The web app of ``csgpt serve``: open a part, pick surfaces, complete it (or edit it), download the result.

The API, all JSON unless a file is downloaded:

* ``GET /api/health``: whether the server is up, the model loaded, whether a request may carry a
  text, whether there is an edit model (``can_edit``), and how many jobs wait;
* ``GET /api/settings``: the decoding settings a completion gets unless it asks for others, their
  help, and the most a request may ask for (the page's fields start from these);
* ``GET /api/examples``: the bundled example parts;
* ``POST /api/parts/example`` ``{"name", "cells"}``, ``POST /api/parts/script`` ``{"text", "name"}``
  and ``POST /api/parts/upload`` (a multipart ``file``: a script or a STEP file): open a part;
  each answers 202 with a job whose result is the part's canonical script and its meshes;
* ``POST /api/complete`` ``{"script", "reuse", "text", ...}``: complete a part within its time
  limit; 202 with a job whose stage says the candidates, their cells and the seconds left, and
  whose result is the completion, its checks and the meshes of input and completion;
* ``POST /api/edit`` ``{"script", "instruction", ...}``: change a whole part by an instruction
  (:func:`csgpt.edit.edit`) within its time limit; 202 with a job whose stage says what the search
  does and the seconds left, and whose result is the edit (the cells removed, the part after it
  as a script in the part's own frame) and the meshes of the part before and after; 503 when the
  server has no edit model;
* ``GET /api/jobs/{id}``: a job's status, stage and place in the queue, and its result when done;
* ``POST /api/jobs/{id}/cancel``: cancel a job (at once when queued, at its next stage when running);
* ``GET /api/jobs/{id}/download/{script|step|stl}``: the completed part (input and completion), or
  the edited part, as a file.

Bad input is answered 4xx with ``{"error": message}`` (a script the reader refuses: 422 with the
reader's message and place; a part with an unbounded or empty cell, or overlapping cells: 422
saying which); a job that fails keeps its error for the page to show. The server answers only
to loopback names and the address it listens on, refuses cross-origin requests that change
anything, and sends the usual security headers (:mod:`csgpt.serve.security`); ``/docs`` and
``/openapi.json`` are off unless :attr:`ServeOptions.api_docs` turns them on. Parts are
opened in one lane of worker threads, completions run in another and edits in a third
(:mod:`csgpt.serve.jobs`), so the event loop only ever waits on the network.
"""

from __future__ import annotations

from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import HTMLResponse, JSONResponse, Response
from starlette.exceptions import HTTPException

from csgpt.errors import CsgptError
from csgpt.serve import page
from csgpt.serve.api import Api, error_response
from csgpt.serve.body_limit import BodyLimit
from csgpt.serve.completion import Completer
from csgpt.serve.editing import Editor
from csgpt.serve.jobs import JobQueue, QueueFull
from csgpt.serve.options import ServeOptions
from csgpt.serve.security import Door

__all__ = ["ServeOptions", "create_app"]


def create_app(
    model: object | str | Path | None = None,
    options: ServeOptions | None = None,
    edit_model: object | str | Path | None = None,
) -> FastAPI:
    """The app, with its own job queue and models.

    Args:
        model: a model from :func:`csgpt.complete.load_model`, the folder of one, the shipped
            models as :meth:`Completer.load` returns them, or ``None`` for the shipped models; a
            folder or the shipped models load on the first completion. With the shipped models a
            request with a text is completed by the text model, one without by the no-text model.
        options: limits and defaults (:class:`ServeOptions`).
        edit_model: the model that edits parts by an instruction: loaded (as :meth:`Editor.load`
            returns it), its folder, or ``None`` for the one that ships
            (:func:`csgpt.edit.default_edit_model_dir`); a folder loads on the first edit. Without
            one, edit requests are answered 503 saying how to give one.
    """
    options = options or ServeOptions()
    completer, editor = Completer(model), Editor(edit_model)
    # Two part workers, so that a slow STEP conversion (in a process of its own) does not hold up the examples.
    lanes = {"part": 2, "complete": 1, "edit": 1}
    jobs = JobQueue(lanes, keep=options.keep_jobs, max_pending=options.max_pending)
    app = _new_app(jobs, options.api_docs)
    app.state.jobs, app.state.completer, app.state.editor, app.state.options = jobs, completer, editor, options
    _add_error_handlers(app)
    _add_page_routes(app)
    Api(completer, editor, jobs, options).add_routes(app)
    app.add_middleware(BodyLimit, max_bytes=options.limits.step_bytes + 65_536)
    app.add_middleware(Door, hosts=options.hosts)  # outermost: a refused request is never read
    return app


def _new_app(jobs: JobQueue, docs: bool) -> FastAPI:
    """The bare app: its queue closed when it stops, the API's documentation served only with ``docs``."""

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        yield
        jobs.close()

    return FastAPI(
        title="csgpt",
        description=__doc__,
        lifespan=lifespan,
        docs_url="/docs" if docs else None,
        redoc_url="/redoc" if docs else None,
        openapi_url="/openapi.json" if docs else None,
    )


def _add_error_handlers(app: FastAPI) -> None:
    """Every error answered as ``{"error": message}``: bad input 422, a full queue 503, the rest by its status."""
    app.add_exception_handler(CsgptError, _csgpt_error)  # type: ignore[arg-type]
    app.add_exception_handler(HTTPException, _http_error)  # type: ignore[arg-type]
    app.add_exception_handler(RequestValidationError, _invalid)  # type: ignore[arg-type]
    app.add_exception_handler(Exception, _internal)


async def _csgpt_error(request: Request, error: CsgptError) -> JSONResponse:
    if isinstance(error, QueueFull):
        return error_response(503, str(error))
    return error_response(422, str(error))


async def _http_error(request: Request, error: HTTPException) -> JSONResponse:
    return error_response(error.status_code, str(error.detail))


async def _invalid(request: Request, error: RequestValidationError) -> JSONResponse:
    problems = "; ".join(f"{'.'.join(str(p) for p in e['loc'][1:]) or 'body'}: {e['msg']}" for e in error.errors())
    return error_response(422, f"bad request: {problems}")


async def _internal(request: Request, error: Exception) -> JSONResponse:
    return error_response(500, f"internal error: {type(error).__name__}: {error}")


def _add_page_routes(app: FastAPI) -> None:
    """The page: ``index.html`` at ``/``, its other assets by name, and no favicon."""
    app.add_api_route("/", _index, methods=["GET"], name="index", include_in_schema=False)
    app.add_api_route("/favicon.ico", _favicon, methods=["GET"], name="favicon", include_in_schema=False)
    for asset_name in page.ASSETS:
        if asset_name != "index.html":
            app.add_api_route(f"/{asset_name}", _asset_route(asset_name), include_in_schema=False)


def _index() -> Response:
    found = page.asset("index.html")
    if found is None:
        return HTMLResponse(page.MISSING_PAGE.replace("{static}", str(page.STATIC)), status_code=503)
    return Response(found[0], media_type=found[1], headers={"cache-control": "no-cache"})


def _favicon() -> Response:
    return Response(status_code=204)


def _asset_route(name: str) -> Any:
    def serve_asset() -> Response:
        found = page.asset(name)
        if found is None:
            return error_response(404, f"{name} is not built: run `make web`")
        return Response(found[0], media_type=found[1], headers={"cache-control": "no-cache"})

    return serve_asset
