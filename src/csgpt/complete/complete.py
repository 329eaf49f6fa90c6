"""Completing a partial part: prompt, grow k candidates under the grammar, check, pick the most likely that passes.

The input is a script (text, file or :class:`~csgpt.script.Script`) or a STEP file, which is
converted first (GEOUNED, verified) and moved to the origin as the training data were. The input
is written again in the script format before it becomes the prompt, so the prompt is exactly what
a model saw in training, whatever numbering the user's script had; the completion refers to the
surfaces by the names of :attr:`Completion.input_script`. The settings and then the input are
checked before the model is loaded (:mod:`csgpt.complete.inputs`): an input that is not a valid
part is refused, since nothing sound can be built on it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from csgpt.complete.grammar import GrammarLimits
from csgpt.complete.inputs import (
    STEP_SUFFIXES,
    check_input,
    prompted_input,
    read_input,
    reuse_surfaces,
    source_name,
)
from csgpt.complete.model import LoadedModel, load_model
from csgpt.complete.sampling import Sample, sample_completions
from csgpt.complete.stepwise import grow_candidates
from csgpt.complete.verdict import CHECKS, Verdict, judge
from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import Surface
from csgpt.errors import CsgptError
from csgpt.script import Script

__all__ = ["STEP_SUFFIXES", "Candidate", "Completion", "complete", "read_input"]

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
        unjudged: how many of those the checks could not judge (the CAD kernel failed on them).
    """

    text: str
    log_prob: float
    tokens: int
    verdict: Verdict
    redraws: int = 0
    unjudged: int = 0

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
    def unjudged(self) -> int:
        """How many cells, over all candidates, were rejected because the checks could not judge them."""
        return sum(c.unjudged for c in self.candidates)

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


def _check_settings(num_candidates: int, temperature: float, max_new_tokens: int, redraws: int) -> None:
    """Refuse settings that cannot sample, naming each one that is wrong (and its flag).

    Raises:
        CsgptError: one or more settings are out of range.
    """
    problems = []
    if num_candidates < 1:
        problems.append(f"num_candidates (--num-candidates) must be at least 1, not {num_candidates}")
    if not (math.isfinite(temperature) and temperature >= 0):
        problems.append(f"temperature (--temperature) must be 0 or more, not {temperature}")
    if max_new_tokens < 1:
        problems.append(f"max_new_tokens (--max-new-tokens) must be at least 1, not {max_new_tokens}")
    if redraws < 0:
        problems.append(f"redraws (--redraws) must not be negative, not {redraws}")
    if problems:
        raise CsgptError("; ".join(problems))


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
        CsgptError: settings out of range; bad input (unreadable script, undefined reuse surface,
            STEP that does not convert, cells unbounded, empty or overlapping); a missing or
            incompatible model, or a prompt too long for the model.
    """
    from csgpt.train.prompts import encode_prompt

    _check_settings(num_candidates, temperature, max_new_tokens, redraws)
    say = progress or (lambda _: None)
    text = (text or "").strip() or None
    say("reading the input")
    name = source_name(source)
    script = read_input(source)
    surfaces = reuse_surfaces(script, reuse)
    prompted, input_script = prompted_input(script, surfaces, name)
    surfaces = tuple(s for s in prompted.reuse)
    say("checking the input")
    check_input(prompted.cells, name)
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
    # Each candidate, why it stopped unfinished (None: it is whole), its cells drawn again, and
    # how many of those the checks could not judge.
    samples: list[tuple[Sample, str | None, int, int]]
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
        samples = [(g.sample, None if g.whole else g.gave_up, g.redraws, g.unjudged) for g in grown]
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
        samples = [(s, None if s.finished else "it did not end within the token limit", 0, 0) for s in sampled]
    say("checking the candidates")
    checking = time.perf_counter()
    candidates = [
        Candidate(s.text, s.log_prob, s.tokens, _judged(s.text, prompted, surfaces, stopped), drawn_again, unjudged)
        for s, stopped, drawn_again, unjudged in samples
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
