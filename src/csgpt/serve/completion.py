"""The server's one door to :mod:`csgpt.complete`: the model, loaded once, and what a completion returns.

Everything the server needs from a completion goes through :class:`Completer` and comes back as
a :class:`CompletionOutcome`, so a change in the completion API is met here and nowhere else.
Without a model of its own the server completes as ``csgpt complete`` does: with the shipped
text model when a request has a text, with the shipped no-text model when it has none
(:class:`ShippedModels`).
The completion's cells are read back from its text with the safe reader, against the input as
the completion saw it, so their surface names continue the input's. A part too long for the model
is cut to fit as ``csgpt complete`` cuts it (``fit``); the outcome is then the whole part, the
completion named as the whole part's surfaces are.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from csgpt.complete.settings import DecodingConfig
from csgpt.errors import CsgptError
from csgpt.script import Script
from csgpt.serve.jobs import Report, progress_reporter

__all__ = ["CompletionOutcome", "Completer", "ShippedModels"]


@dataclass(frozen=True)
class CompletionOutcome:
    """What became of a completion request.

    Attributes:
        input: the input part, with the surface names the completion used.
        completion: the best candidate's cells (``names`` holds every name in scope), or ``None``.
        completion_script: the best candidate's text, or ``None``.
        full_script: input and completion as one script, or ``None``.
        checks: what was checked for the best candidate, and whether it passed.
        candidates: each candidate's log-probability, whether it passed, its problems, and how
            far (mm) it reaches past the one face it is built on (``overhang``, None when not so)
            and how far the model's cells reached before they were cut back to it (``trimmed``).
        why_none: why no candidate passed, when none did.
        model: the folder of the model that completed it.
        timed_out: whether the time limit stopped the search.
        seconds: how long the search took (sampling and checks).
        note: what the completion is, in the describer's words ("block on top"), or None.
    """

    input: Script
    completion: Script | None
    completion_script: str | None
    full_script: str | None
    checks: dict[str, bool] = field(default_factory=dict)
    candidates: tuple[dict[str, Any], ...] = ()
    why_none: str | None = None
    model: str | None = None
    timed_out: bool = False
    seconds: float | None = None
    note: str | None = None

    @property
    def passed(self) -> bool:
        return self.completion is not None


@dataclass(frozen=True)
class ShippedModels:
    """The models that ship with csgpt, loaded: what :meth:`Completer.load` returns when it has no folder.

    Attributes:
        no_text: the model for prompts without a text.
        text: the model for prompts with a text, or ``None`` when this installation ships none.
    """

    no_text: object
    text: object | None = None

    def for_text(self, text: str | None) -> object:
        """The model that completes a prompt with (or without) this text.

        Raises:
            CsgptError: a text is given and no text model ships.
        """
        if text is None:
            return self.no_text
        if self.text is None:
            raise CsgptError("this installation ships no text model: leave out the text")
        return self.text


class Completer:
    """Completes parts with one model (or the shipped pair), loaded on first use and kept.

    Args:
        model: a model from :func:`csgpt.complete.load_model`, the folder of one, the loaded
            :class:`ShippedModels`, or ``None`` for the models that ship with csgpt (one for
            prompts with a text, one for those without).
    """

    def __init__(self, model: object | str | Path | None = None) -> None:
        self._source: str | Path | None = None
        self._model: object | None = None
        if model is None or isinstance(model, (str, Path)):
            self._source = model
        else:
            self._model = model
        self._used = self._model is not None

    @property
    def loaded(self) -> bool:
        """Whether the model is in memory (the first completion waits for it otherwise)."""
        return self._used

    @property
    def source(self) -> str:
        """Where the model comes from, in words."""
        if isinstance(self._model, ShippedModels) or (self._model is None and self._source is None):
            return "the shipped models"
        if self._model is not None:
            return str(getattr(self._model, "folder", "a model loaded by the caller"))
        return str(self._source)

    @property
    def accepts_text(self) -> bool | None:
        """Whether a request may carry a text (None: not known until the model is loaded)."""
        if isinstance(self._model, ShippedModels):
            return self._model.text is not None
        if self._model is not None:
            return bool(getattr(self._model, "with_text", False))
        if self._source is None:
            return bool(_api().default_model_dir(True).is_dir())
        return None

    def load(self) -> object:
        """Load the model now; the shipped models are both loaded, and returned as :class:`ShippedModels`.

        What it returns may be given to a new :class:`Completer` (or :func:`csgpt.serve.create_app`),
        which then completes as this one does.

        Raises:
            CsgptError: completion is not installed, or the model cannot be loaded.
        """
        api = _api()
        if self._model is not None:
            return self._model
        if self._source is not None:
            self._model = api.load_model(self._source)
        else:
            text = api.load_model(None, with_text=True) if api.default_model_dir(True).is_dir() else None
            self._model = ShippedModels(api.load_model(None, with_text=False), text)
        self._used = True
        return self._model

    def _model_for(self, text: str | None) -> object:
        """What :func:`csgpt.complete.complete` is given as its model for a request with (or without) a text."""
        if isinstance(self._model, ShippedModels):
            return self._model.for_text(text)
        return self._model if self._model is not None else self._source

    def complete(
        self,
        script: Script | str,
        reuse: Sequence[str],
        text: str | None,
        settings: DecodingConfig = DecodingConfig(),  # noqa: B008 (a frozen value)
        report: Report | None = None,
    ) -> CompletionOutcome:
        """Complete a part at the surfaces named in ``reuse``, steered by ``text``.

        Raises:
            CsgptError: the model cannot be loaded, or the request cannot be completed (the
                message says why); a completion whose candidates all fail is not an error.
        """

        say = progress_reporter(report)
        result = _api().complete(
            script,
            reuse=list(reuse),
            text=text,
            model=self._model_for(text),
            config=settings,
            progress=say,
            fit=True,
            on_faces=True,
        )
        self._used = True
        # read from input_script by the completion, its names the script's; the whole part if cut to fit
        context = result.whole_input or result.input
        model = str(result.settings.get("model")) if result.settings.get("model") else None
        candidates = tuple(
            {
                "passed": bool(c.passed),
                "log_prob": float(c.log_prob),
                "tokens": int(getattr(c, "tokens", 0)),
                "problems": [str(p) for p in c.problems],
                "overhang": None if c.overhang is None else float(c.overhang),
                "trimmed": None if getattr(c, "trimmed", None) is None else float(c.trimmed),
            }
            for c in result.candidates
        )
        timed_out, seconds = bool(result.timed_out), round(float(result.seconds), 2)
        if result.best is None:
            why = result.why_none()
            return CompletionOutcome(context, None, None, None, {}, candidates, why, model, timed_out, seconds)
        context, completion, completion_text, full_script = _named_alike(result)
        return CompletionOutcome(
            context,
            completion,
            completion_text,
            full_script,
            {str(k): bool(v) for k, v in result.checks.items()},
            candidates,
            model=model,
            timed_out=timed_out,
            seconds=seconds,
            note=result.note,
        )


def _named_alike(result: Any) -> tuple[Script, Script, str, str]:
    """The input, the best completion's cells (every name in scope), its text and the full script, named alike.

    As the completion saw them; for a part cut to fit (``whole_input``), the whole part and the
    completion as :meth:`~csgpt.complete.Completion.full_script` writes them, one set of names.
    """
    from csgpt.script import read_completion, read_script
    from csgpt.script.writer import write_pair

    if result.whole_input is None:
        return result.input, result.best.script, result.completion_script(), result.full_script()
    input_text, completion_text = write_pair(result.whole_input.cells, result.cells)  # as full_script() writes them
    context = read_script(input_text, "<the whole part>")
    return context, read_completion(completion_text, context), completion_text, input_text + completion_text


def _api() -> Any:
    """The completion module, or an error that says what is missing."""
    try:
        import csgpt.complete as api
    except ImportError as e:
        raise CsgptError(
            f"completion is not available ({e}): install csgpt with the train and complete extras"
        ) from None
    return api
