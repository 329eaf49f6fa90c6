"""The routes of the server's API (listed in :mod:`csgpt.serve.app`), and the JSON they answer.

:class:`Api` holds what every route works with (the job queue, the completer, the editor and the
options); each route is one of its methods, registered by :meth:`Api.add_routes`. Parts are
opened, and completions and edits run, as jobs of the queue, so a route only checks the request
and submits its work.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Annotated, Any

from fastapi import FastAPI, File, Form, UploadFile
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import FileResponse, JSONResponse, Response
from pydantic import BaseModel, Field
from starlette.background import BackgroundTask
from starlette.exceptions import HTTPException

from csgpt.complete.settings import DecodingConfig
from csgpt.errors import CsgptError, ScriptError, abridged
from csgpt.render.views import INPUT_COLOR, OUTPUT_COLORS
from csgpt.script import Script, read_script
from csgpt.script.reuse import undefined_names
from csgpt.serve import page
from csgpt.serve.completion import Completer, CompletionOutcome
from csgpt.serve.downloads import FORMATS, write_download
from csgpt.serve.editing import Editor, EditOutcome
from csgpt.serve.jobs import Job, JobQueue, Report
from csgpt.serve.mesh import mesh_payload
from csgpt.serve.options import ServeOptions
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

__all__ = ["Api", "CompleteRequest", "EditRequest", "ExampleRequest", "ScriptRequest", "error_response"]

JOB_ID = re.compile(r"[0-9a-f]{24}")
MAX_TEXT = 300
MAX_INSTRUCTION = 300
MAX_REUSE = 64
MAX_NAME_SHOWN = 20
"""The most characters of a name that an error message repeats."""
NO_JOB = "no such job: it never was, or its result was dropped to make room"
DOWNLOADABLE = {"completion": ("full_script", "completed"), "edit": ("after_script", "edited")}
"""For each kind of result that can be downloaded: the key of its part's script, and the file name's ending."""


class ExampleRequest(BaseModel):
    name: str = Field(max_length=100, description="an example of csgpt.examples.EXAMPLES")
    cells: int | None = Field(default=None, ge=1, description="keep only the first cells")


class ScriptRequest(BaseModel):
    text: str = Field(description="a part script in csgpt's format")
    name: str | None = Field(default=None, max_length=200, description="what to call it")


class DecodingRequest(BaseModel):
    """The decoding settings a completion or an edit request may ask for (the server's own where left out)."""

    num_candidates: int | None = Field(default=None, ge=1)
    max_new_tokens: int | None = Field(default=None, ge=1)
    temperature: float | None = Field(default=None, gt=0.0, le=5.0)
    seed: int | None = Field(default=None, ge=0, lt=2**32)
    time_limit: float | None = Field(default=None, gt=0.0, description="seconds the search may take")


class CompleteRequest(DecodingRequest):
    script: str = Field(description="the input part's script")
    reuse: list[str] = Field(default_factory=list, max_length=MAX_REUSE, description="surfaces to reuse, S<n>")
    text: str | None = Field(default=None, max_length=MAX_TEXT, description="what to add, in words")
    name: str | None = Field(default=None, max_length=200, description="the part's name, for downloads")


class EditRequest(DecodingRequest):
    script: str = Field(description="the part's script")
    instruction: str = Field(max_length=MAX_INSTRUCTION, description="what to change, in words, on one line")
    name: str | None = Field(default=None, max_length=200, description="the part's name, for downloads")


def error_response(status: int, message: str) -> JSONResponse:
    """The answer to a request that failed: ``{"error": message}`` with its status."""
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
        "note": outcome.note,
        "model": outcome.model,
        "timed_out": outcome.timed_out,
        "seconds": outcome.seconds,
        "completion_script": outcome.completion_script,
        "full_script": outcome.full_script,
        "mesh": mesh_payload((*inputs, *added), names, len(inputs), colors),
        "downloads": list(FORMATS) if outcome.passed else [],
    }
    return result


def _edit_result(outcome: EditOutcome, part: LoadedPart, name: str) -> dict[str, Any]:
    before = part.script.cells
    after = outcome.after
    result: dict[str, Any] = {
        "kind": "edit",
        "name": name,
        "instruction": outcome.instruction,
        "passed": outcome.passed,
        "why_none": outcome.why_none,
        "removed": list(outcome.removed),
        "changed": list(outcome.changed),
        "cells": {"before": len(before), "after": len(after.cells) if after else None, "added": outcome.added},
        "candidates": list(outcome.candidates),
        "model": outcome.model,
        "timed_out": outcome.timed_out,
        "seconds": outcome.seconds,
        "after_script": outcome.after_script,
        "meshes": {
            "before": mesh_payload(before, part.script.names, len(before), [INPUT_COLOR] * len(before)),
            "after": None,
        },
        "downloads": list(FORMATS) if outcome.passed else [],
    }
    if after is not None:
        colors = [INPUT_COLOR] * outcome.kept + [OUTPUT_COLORS[k % len(OUTPUT_COLORS)] for k in range(outcome.added)]
        result["meshes"]["after"] = mesh_payload(after.cells, after.names, outcome.kept, colors)
    return result


class Api:
    """The API's routes over one job queue, completer, editor and set of options."""

    def __init__(self, completer: Completer, editor: Editor, jobs: JobQueue, options: ServeOptions) -> None:
        self.completer, self.editor, self.jobs, self.options = completer, editor, jobs, options

    def add_routes(self, app: FastAPI) -> None:
        """Register every route of the API on ``app``, in the order the app's docstring lists them."""
        app.add_api_route("/api/health", self.health, methods=["GET"])
        app.add_api_route("/api/settings", self.settings, methods=["GET"])
        app.add_api_route("/api/examples", self.list_examples, methods=["GET"])
        app.add_api_route("/api/parts/example", self.open_example, methods=["POST"], status_code=202)
        app.add_api_route("/api/parts/script", self.open_script, methods=["POST"], status_code=202)
        app.add_api_route("/api/parts/upload", self.upload, methods=["POST"], status_code=202)
        app.add_api_route("/api/complete", self.complete, methods=["POST"], status_code=202)
        app.add_api_route("/api/edit", self.edit, methods=["POST"], status_code=202)
        app.add_api_route("/api/jobs/{job_id}", self.job_status, methods=["GET"])
        app.add_api_route("/api/jobs/{job_id}/cancel", self.cancel, methods=["POST"])
        app.add_api_route("/api/jobs/{job_id}/download/{fmt}", self.download, methods=["GET"])

    def _submit(self, lane: str, work: Callable[[Report], dict[str, Any]]) -> JSONResponse:
        job = self.jobs.submit(lane, work)
        return JSONResponse(_job_json(job, self.jobs), status_code=202)

    def _open_part(self, load: Callable[[Report], LoadedPart]) -> JSONResponse:
        return self._submit("part", lambda report: _part_result(load(report)))

    def _job(self, job_id: str) -> Job | None:
        return self.jobs.get(job_id) if JOB_ID.fullmatch(job_id) else None

    def health(self) -> dict[str, Any]:
        try:
            accepts_text = self.completer.accepts_text
        except CsgptError:
            accepts_text = None
        return {
            "ok": True,
            "page_built": page.built(),
            "model": self.completer.source,
            "model_loaded": self.completer.loaded,
            "accepts_text": accepts_text,
            "edit_model": self.editor.source,
            "edit_model_loaded": self.editor.loaded,
            "can_edit": self.editor.available,
            "pending": {lane: self.jobs.pending(lane) for lane in ("part", "complete", "edit")},
        }

    def settings(self) -> dict[str, Any]:
        options = self.options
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
                "instruction": MAX_INSTRUCTION,
            },
            "can_edit": self.editor.available,
        }

    def list_examples(self) -> list[dict[str, object]]:
        return examples()

    def open_example(self, request: ExampleRequest) -> JSONResponse:
        part = example_part(request.name, request.cells)  # a bad name or count is answered at once
        return self._open_part(lambda report: part)

    def open_script(self, request: ScriptRequest) -> JSONResponse:
        _check_script_size(request.text, self.options.limits)
        part = script_part(request.text, display_name(request.name, "script"))
        return self._open_part(lambda report: part)

    async def upload(
        self, file: Annotated[UploadFile, File()], name: Annotated[str | None, Form()] = None
    ) -> JSONResponse:
        limits = self.options.limits
        shown = display_name(name or file.filename, "upload")
        data = await file.read(max(limits.script_bytes, limits.step_bytes) + 1)
        if is_step(data):
            if len(data) > limits.step_bytes:
                return error_response(413, f"{shown}: a STEP file may have {limits.step_bytes} bytes at most")
            return self._open_part(lambda report: step_part(data, shown, report))
        if len(data) > limits.script_bytes:
            return error_response(413, f"{shown}: a script may have {limits.script_bytes} bytes at most")
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            return error_response(415, f"{shown}: neither a STEP file nor a script in UTF-8")
        part = await run_in_threadpool(script_part, text, shown)
        return self._open_part(lambda report: part)

    def complete(self, request: CompleteRequest) -> JSONResponse:
        completer = self.completer
        _check_script_size(request.script, self.options.limits)
        part = script_part(request.script, "<input>")
        reuse = _check_reuse(request.reuse, part.script)
        text = _check_text(request.text)
        if text is not None and completer.accepts_text is False:
            raise CsgptError(f"the model ({completer.source}) was trained without texts: leave out the text")
        settings = _settings(request, self.options)
        name = display_name(request.name, "part")

        def work(report: Report) -> dict[str, Any]:
            outcome = completer.complete(part.text, reuse, text, settings, report)
            report("meshing the completion", None)
            return _completion_result(outcome, name, reuse, text)

        return self._submit("complete", work)

    def edit(self, request: EditRequest) -> JSONResponse:
        editor = self.editor
        if not editor.available:
            return error_response(503, editor.unavailable())
        _check_script_size(request.script, self.options.limits)
        part = script_part(request.script, "<input>")
        instruction = _check_instruction(request.instruction)
        settings = _settings(request, self.options)
        name = display_name(request.name, "part")

        def work(report: Report) -> dict[str, Any]:
            outcome = editor.edit(part.text, instruction, settings, report)
            report("meshing the part before and after", None)
            return _edit_result(outcome, part, name)

        return self._submit("edit", work)

    def job_status(self, job_id: str) -> JSONResponse:
        job = self._job(job_id)
        if job is None:
            return error_response(404, NO_JOB)
        return JSONResponse(_job_json(job, self.jobs, with_result=True))

    def cancel(self, job_id: str) -> JSONResponse:
        job = self.jobs.cancel(job_id) if JOB_ID.fullmatch(job_id) else None
        if job is None:
            return error_response(404, NO_JOB)
        return JSONResponse(_job_json(job, self.jobs))

    def download(self, job_id: str, fmt: str) -> Response:
        if fmt not in FORMATS:
            return error_response(404, f"no download format {fmt!r}; use one of {', '.join(FORMATS)}")
        job = self._job(job_id)
        result = job.result if job is not None else None
        if result is None or result.get("kind") not in DOWNLOADABLE or not result["passed"]:
            return error_response(
                404, "no completed or edited part for that job: it is not done, found none that passed, or was dropped"
            )
        key, ending = DOWNLOADABLE[result["kind"]]
        script = result[key]
        cells = read_script(script, f"<{ending} part>").cells
        stem = re.sub(r"[^A-Za-z0-9.-]+", "_", result["name"]).strip("_.") or "part"
        file = write_download(fmt, f"{stem}-{ending}", script, cells)
        return FileResponse(
            file.path, media_type=file.media_type, filename=file.filename, background=BackgroundTask(file.remove)
        )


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


def _check_instruction(instruction: str) -> str:
    """The instruction without the spaces around it; a blank or multi-line one is refused."""
    one = instruction.strip()
    if not one:
        raise CsgptError(
            "bad request: the instruction is blank: say what to change, e.g. 'make the plate 3 mm thicker'"
        )
    if "\n" in one or "\r" in one:
        raise CsgptError("bad request: the instruction must be one line")
    return one


def _settings(request: DecodingRequest, options: ServeOptions) -> DecodingConfig:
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
