"""Completing a partial part: prompt, grow k candidates under the grammar, check, pick the most likely that passes.

The input is a script (text, file or :class:`~csgpt.script.Script`) or a STEP file, which is
converted first (GEOUNED, verified) and moved to the origin as the training data were. The input
is written again in the script format before it becomes the prompt, so the prompt is exactly what
a model saw in training, whatever numbering the user's script had; the completion refers to the
surfaces by the names of :attr:`Completion.input_script`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from csgpt.complete.grammar import GrammarLimits
from csgpt.complete.model import LoadedModel, load_model
from csgpt.complete.sampling import Sample, sample_completions
from csgpt.complete.stepwise import grow_candidates
from csgpt.complete.verdict import CHECKS, Verdict, judge
from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import Surface
from csgpt.errors import CsgptError
from csgpt.script import Script, read_script, read_script_file
from csgpt.script.writer import write_script

__all__ = ["STEP_SUFFIXES", "Candidate", "Completion", "complete", "read_input"]

STEP_SUFFIXES = (".step", ".stp")
DEFAULT_LIMITS = GrammarLimits()
FAILURES = {
    "parses": "did not parse or did not end",
    "cells_valid": "unbounded or empty cells",
    "overlap_free": "overlapping cells",
    "connected": "cells apart from the input",
    "reuse_used": "reuse surfaces left unused",
}
"""How :meth:`Completion.why_none` names each failed check of :data:`~csgpt.complete.verdict.CHECKS`."""


@dataclass(frozen=True)
class Candidate:
    """One sampled completion and what the checks said of it.

    Attributes:
        text: the completion as the model wrote it (without the end marker).
        log_prob: the model's log-probability of it (sum over its tokens).
        tokens: its length in tokens.
        verdict: the checks' findings.
        redraws: how many of its cells were rejected as they were written and drawn again.
    """

    text: str
    log_prob: float
    tokens: int
    verdict: Verdict
    redraws: int = 0

    @property
    def passed(self) -> bool:
        return self.verdict.passed

    @property
    def script(self) -> Script | None:
        return self.verdict.script

    @property
    def problems(self) -> tuple[str, ...]:
        return self.verdict.problems


@dataclass(frozen=True)
class Completion:
    """The result of :func:`complete`.

    Attributes:
        input: the input part as prompted (named as in ``input_script``).
        input_script: the input script the prompt was made of, with its reuse line.
        reuse: the surfaces the completion had to use.
        text: the text of the prompt, if any.
        candidates: every candidate, in sampling order.
        best: the most likely candidate that passed every check, or None.
        seconds: wall time of model loading excluded, sampling and checks included.
        settings: the decoding settings and the model folder.
        timings: seconds of each stage (``sampling``, with the checks of each cell as it is
            written; ``checks``, those of the whole candidates).
    """

    input: Script
    input_script: str
    reuse: tuple[Surface, ...]
    text: str | None
    candidates: tuple[Candidate, ...]
    best: Candidate | None
    seconds: float
    settings: dict[str, Any] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def reuse_names(self) -> tuple[str, ...]:
        names = {s: n for n, s in self.input.names.items()}
        return tuple(names[s] for s in self.reuse)

    @property
    def rejected(self) -> int:
        """How many candidates the checks rejected."""
        return sum(not c.passed for c in self.candidates)

    @property
    def redraws(self) -> int:
        """How many cells, over all candidates, were rejected as they were written and drawn again."""
        return sum(c.redraws for c in self.candidates)

    @property
    def most_likely(self) -> Candidate | None:
        """The best candidate if one passed, else the most likely one that parsed, else the most likely."""
        if self.best is not None:
            return self.best
        parsed = [c for c in self.candidates if c.script is not None]
        pool = parsed or list(self.candidates)
        return max(pool, key=lambda c: c.log_prob) if pool else None

    @property
    def cells(self) -> tuple[Cell, ...]:
        """The best completion's cells."""
        return self._best().verdict.script.cells  # type: ignore[union-attr]

    @property
    def checks(self) -> dict[str, bool]:
        """What was checked of the best candidate (empty when none passed)."""
        return dict(self.best.verdict.checks) if self.best else {}

    def _best(self) -> Candidate:
        if self.best is None:
            raise CsgptError(self.why_none())
        return self.best

    def completion_script(self) -> str:
        """The best completion's text, ending with a newline."""
        return self._best().text.rstrip("\n") + "\n"

    def full_script(self) -> str:
        """The input followed by the best completion: one script that OpenMC runs."""
        return self.input_script.rstrip("\n") + "\n" + self.completion_script()

    def why_none(self) -> str:
        """Why no candidate passed: how many candidates failed each check, and the most likely one's problems."""
        if self.best is not None:
            return ""
        n = len(self.candidates)
        counts = {check: sum(c.verdict.checks.get(check) is False for c in self.candidates) for check in CHECKS}
        listed = ", ".join(f"{FAILURES[k]} ({v} of {n})" for k, v in counts.items() if v)
        likely = self.most_likely
        example = f"; the most likely: {'; '.join(likely.problems)}" if likely is not None else ""
        return f"none of the {n} candidates passed the checks: {listed}{example}"


def _judged(text: str, context: Script, reuse: tuple[Surface, ...], stopped: str | None) -> Verdict:
    """The checks' verdict on a candidate; one that stopped unfinished fails to parse, saying why it stopped."""
    if stopped is not None:
        return Verdict(None, {"parses": False}, (f"it stopped unfinished: {stopped}",))
    return judge(text, context, reuse)


def _converted(path: Path) -> Script:
    from csgpt.convert.isolated import convert_isolated
    from csgpt.dataset.canonical import at_origin

    return read_script(write_script(at_origin(convert_isolated(path))), str(path))


def read_input(source: Script | str | Path) -> Script:
    """The input part of a completion.

    Args:
        source: a read script; script text (any string with a line break or ``openmc``); or the
            path of a script or of a STEP file (``.step``/``.stp``, converted and moved to the origin).

    Raises:
        CsgptError: the file is missing, the script does not parse, or the STEP does not convert.
    """
    if isinstance(source, Script):
        return source
    if isinstance(source, str) and ("\n" in source or "openmc" in source):
        return read_script(source)
    path = Path(source)
    if not path.is_file():
        raise CsgptError(f"{path}: no such file; give a script (.py) or a STEP file (.step, .stp)")
    if path.suffix.lower() in STEP_SUFFIXES:
        return _converted(path)
    return read_script_file(path)


def _reuse(script: Script, names: Sequence[str] | None) -> tuple[Surface, ...]:
    if names is None:
        if not script.reuse:
            raise CsgptError(
                "the input has no reuse line: name the surfaces to build on with --reuse S2,S6 "
                f"(its surfaces are {_span(script)})"
            )
        return script.reuse
    if not names:
        raise CsgptError("give at least one reuse surface: a completion builds on the surfaces it reuses")
    missing = [n for n in names if n not in script.names]
    if missing:
        raise CsgptError(
            f"reuse surfaces {', '.join(missing)} are not defined by the input (it defines {_span(script)})"
        )
    return tuple(dict.fromkeys(script.names[n] for n in names))


def _span(script: Script) -> str:
    return f"S1..S{len(script.names)}" if script.names else "none"


def _prompted(script: Script, reuse: tuple[Surface, ...]) -> tuple[Script, str]:
    used = {s for c in script.cells for s in c.surfaces}
    idle = [n for n, s in script.names.items() if s in reuse and s not in used]
    if idle:
        raise CsgptError(f"reuse surfaces {', '.join(idle)} are defined but no cell of the input uses them")
    text = write_script(script.cells, reuse)
    return read_script(text), text


def complete(
    source: Script | str | Path,
    reuse: Sequence[str] | None = None,
    text: str | None = None,
    model: LoadedModel | str | Path | None = None,
    *,
    num_candidates: int = 8,
    temperature: float = 0.8,
    max_new_tokens: int = 768,
    seed: int = 0,
    constrained: bool = True,
    stepwise: bool = True,
    redraws: int = 48,
    limits: GrammarLimits = DEFAULT_LIMITS,
    progress: Callable[[str], None] | None = None,
) -> Completion:
    """Complete a partial part at the surfaces ``reuse``, optionally steered by ``text``.

    Args:
        source: the input (see :func:`read_input`).
        reuse: names of the input's surfaces the completion must use; None: the input's reuse line.
        text: what the completion should be ("boss on top"); None or blank for none.
        model: a loaded model, a model folder, or None for the default model (the text one when
            a text is given).
        num_candidates: candidates sampled in one batch.
        temperature: sampling temperature; 0 samples one greedy candidate.
        max_new_tokens: the most tokens per candidate.
        seed: seed of the sampling: the same seed, input and model give the same candidates.
        constrained: decode under the script grammar (False only to measure what it buys).
        stepwise: check each cell as it is written and draw a rejected one again, and let no
            candidate end before it uses every reuse surface (:mod:`csgpt.complete.stepwise`);
            False: whole candidates, checked when they end, as the paper samples.
        redraws: with ``stepwise``, how many rejected cells a candidate may draw again.
        limits: the grammar's bounds on one completion.
        progress: called with a short line at each stage.

    Raises:
        CsgptError: bad input (unreadable script, undefined reuse surface, STEP that does not
            convert), a missing or incompatible model, or a prompt too long for the model.
    """
    from csgpt.train.prompts import encode_prompt

    if redraws < 0:
        raise CsgptError("redraws must not be negative")
    say = progress or (lambda _: None)
    text = (text or "").strip() or None
    say("reading the input")
    script = read_input(source)
    surfaces = _reuse(script, reuse)
    prompted, input_script = _prompted(script, surfaces)
    surfaces = tuple(s for s in prompted.reuse)
    say("loading the model")
    loaded = model if isinstance(model, LoadedModel) else load_model(model, with_text=text is not None)
    if text is not None and not loaded.with_text:
        raise CsgptError(
            f"the model {loaded.folder} was trained without texts: leave out the text, or use a text model"
        )
    start = time.perf_counter()
    prompt_ids = encode_prompt(loaded.tokenizer, input_script, text)
    grammar = loaded.grammar(len(prompted.names), len(prompted.cells), limits) if constrained else None
    say(f"sampling {1 if temperature == 0 else num_candidates} candidates")
    # Each candidate, why it stopped unfinished (None: it is whole), and its cells drawn again.
    samples: list[tuple[Sample, str | None, int]]
    if stepwise:
        grown = grow_candidates(
            loaded,
            prompt_ids,
            prompted,
            surfaces,
            num=num_candidates,
            temperature=temperature,
            max_new_tokens=max_new_tokens,
            seed=seed,
            grammar=grammar,
            redraws=redraws,
            progress=say,
        )
        samples = [(g.sample, None if g.whole else g.gave_up, g.redraws) for g in grown]
    else:
        sampled = sample_completions(
            loaded,
            prompt_ids,
            num=num_candidates,
            temperature=temperature,
            max_new_tokens=max_new_tokens,
            seed=seed,
            grammar=grammar,
        )
        samples = [(s, None if s.finished else "it did not end within the token limit", 0) for s in sampled]
    say("checking the candidates")
    checking = time.perf_counter()
    candidates = [
        Candidate(s.text, s.log_prob, s.tokens, _judged(s.text, prompted, surfaces, stopped), drawn_again)
        for s, stopped, drawn_again in samples
    ]
    timings = {"sampling": checking - start, "checks": time.perf_counter() - checking}
    passed = [c for c in candidates if c.passed]
    best = max(passed, key=lambda c: c.log_prob) if passed else None
    settings = {
        "model": str(loaded.folder),
        "num_candidates": num_candidates,
        "temperature": temperature,
        "max_new_tokens": max_new_tokens,
        "seed": seed,
        "constrained": constrained,
        "stepwise": stepwise,
        "redraws": redraws,
    }
    return Completion(
        prompted, input_script, surfaces, text, tuple(candidates), best, time.perf_counter() - start, settings, timings
    )
