"""The server's one door to :mod:`csgpt.edit`: the edit model, loaded once, and what an edit returns.

Everything the server needs from an edit goes through :class:`Editor` and comes back as an
:class:`EditOutcome`, as completions go through :class:`csgpt.serve.completion.Completer`. The
part after the edit is read back from its script, in the part's own frame (where the page shows
the part), its kept cells first and its added cells after them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from csgpt.complete.settings import DecodingConfig
from csgpt.errors import CsgptError
from csgpt.script import Script, read_script
from csgpt.serve.jobs import Report, progress_reporter

__all__ = ["EditOutcome", "Editor"]


@dataclass(frozen=True)
class EditOutcome:
    """What became of an edit request.

    Attributes:
        instruction: the instruction, as the model was given it.
        after: the part after the edit, in the part's own frame (kept cells, then added ones), or ``None``.
        after_script: its script, or ``None``.
        kept: how many of ``after``'s cells were kept from the part (the rest were added).
        removed: the names of the part's cells that the edit removed (``C2``); for a change, those
            that use a changed surface.
        candidates: each answer's log-probability, its remove line, whether it passed, and its problems.
        why_none: why no answer passed, when none did.
        model: the folder of the model that edited it.
        timed_out: whether the time limit stopped the search.
        seconds: how long the search took.
        changed: the names of the surfaces the edit gave new numbers (``S7``), for a change.
    """

    instruction: str
    after: Script | None
    after_script: str | None
    kept: int = 0
    removed: tuple[str, ...] = ()
    candidates: tuple[dict[str, Any], ...] = ()
    why_none: str | None = None
    model: str | None = None
    timed_out: bool = False
    seconds: float | None = None
    changed: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        return self.after is not None

    @property
    def added(self) -> int:
        return len(self.after.cells) - self.kept if self.after is not None else 0


class Editor:
    """Edits parts with one edit model, loaded on first use and kept.

    Args:
        model: a model from :func:`csgpt.complete.load_model` trained on edit rows, the folder of
            one, or ``None`` for the edit model that ships with csgpt
            (:func:`csgpt.edit.default_edit_model_dir`).
    """

    def __init__(self, model: object | str | Path | None = None) -> None:
        self._folder: Path | None = None
        self._model: object | None = None
        if model is None or isinstance(model, (str, Path)):
            self._folder = Path(model) if model is not None else _default_folder()
        else:
            self._model = model

    @property
    def loaded(self) -> bool:
        """Whether the model is in memory (the first edit waits for it otherwise)."""
        return self._model is not None

    @property
    def source(self) -> str:
        """Where the model comes from, in words."""
        if self._model is not None:
            return str(getattr(self._model, "folder", "a model loaded by the caller"))
        return str(self._folder) if self._folder is not None else "the shipped edit model (not installed)"

    @property
    def available(self) -> bool:
        """Whether there is a model to edit with: loaded, or a folder that exists."""
        return self._model is not None or (self._folder is not None and self._folder.is_dir())

    def unavailable(self) -> str:
        """Why this server cannot edit, and the flag that fixes it ("" when it can)."""
        if self.available:
            return ""
        return (
            f"this server has no edit model (no folder {self.source}): start it with "
            "`csgpt serve --edit-model DIR`, DIR a `csgpt train` output trained on edit rows"
        )

    def load(self) -> object:
        """Load the model now; what it returns may be given to a new :class:`Editor` (or ``create_app``).

        Raises:
            CsgptError: editing is not installed, there is no model, or it cannot be loaded.
        """
        if self._model is None:
            if not self.available:
                raise CsgptError(self.unavailable())
            _api()  # says what is missing when editing is not installed
            from csgpt.complete.model import load_model

            self._model = load_model(self._folder)
        return self._model

    def edit(
        self,
        script: Script | str,
        instruction: str,
        settings: DecodingConfig = DecodingConfig(),  # noqa: B008 (a frozen value)
        report: Report | None = None,
    ) -> EditOutcome:
        """Edit a part by an instruction.

        Raises:
            CsgptError: no model, the model cannot be loaded, or the request cannot be edited (the
                message says why); an edit whose answers all fail is not an error.
        """

        say = progress_reporter(report)
        if not self.loaded and report is not None:
            report("loading the edit model", None)
        result = _api().edit(script, instruction, self.load(), settings, progress=say)
        model = str(result.settings.get("model")) if result.settings.get("model") else None
        candidates = tuple(
            {
                "passed": bool(c.passed),
                "log_prob": float(c.log_prob),
                "removes": c.text.split("\n", 1)[0],
                "problems": [str(c.stopped)] if c.stopped else [str(p) for p in c.verdict.problems],
            }
            for c in result.candidates
        )
        timed_out, seconds = bool(result.timed_out), round(float(result.seconds), 2)
        if not result.passed:
            why = result.why_none()
            return EditOutcome(result.instruction, None, None, 0, (), candidates, why, model, timed_out, seconds)
        after_script = result.after_script()
        return EditOutcome(
            result.instruction,
            read_script(after_script, "<edited part>"),
            after_script,
            len(result.kept),
            tuple(result.removed),
            candidates,
            changed=tuple(result.changed),
            model=model,
            timed_out=timed_out,
            seconds=seconds,
        )


def _default_folder() -> Path | None:
    try:
        return Path(_api().default_edit_model_dir())
    except CsgptError:
        return None


def _api() -> Any:
    """The edit module, or an error that says what is missing."""
    try:
        import csgpt.edit as api
    except ImportError as e:
        raise CsgptError(f"editing is not available ({e}): install csgpt with the train and complete extras") from None
    return api
