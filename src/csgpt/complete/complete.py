"""Completing a partial part: prompt, grow k candidates under the grammar, check, pick the best that passes.

The input is a script (text, file or :class:`~csgpt.script.Script`) or a STEP file, which is
converted first (GEOUNED, verified) and moved to the origin as the training data were. The input
is written again in the script format before it becomes the prompt, so the prompt is exactly what
a model saw in training, whatever numbering the user's script had; the completion refers to the
surfaces by the names of :attr:`Completion.input_script`. The settings and then the input are
checked before the model is loaded (:mod:`csgpt.complete.inputs`): an input that is not a valid
part is refused, since nothing sound can be built on it. The decoding settings are one
:class:`~csgpt.complete.settings.DecodingConfig`; its time limit starts once the model is loaded,
and when it is reached the search stops and the best candidate that passed so far wins.

The best candidate is the most likely one that passed; with a text, the one that has most of what
the text says (the describer reads the text and each candidate's cells:
:mod:`csgpt.annotate.following`), and of those the most likely. A text in words the describer does
not read leaves the choice to the model. Built on one face, a candidate that stays on the face
comes before one that reaches past its edges (:mod:`csgpt.complete.footprint`), after the text;
one that runs past the face's outline is cut back to it and stays on the face, if the cut cells
keep clear of its openings and pass the checks again (:attr:`Candidate.trimmed`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from types import MappingProxyType
from typing import Any

from csgpt.annotate.describe import describe
from csgpt.annotate.following import read_text, text_following_cells
from csgpt.complete.budget import Deadline, Progress, ProgressCallback
from csgpt.complete.footprint import Footprint, footprint, stays
from csgpt.complete.frame import Frame, face_frame, face_scale, in_axis_order, standing_box, whole_sides
from csgpt.complete.grammar import GrammarLimits
from csgpt.complete.inputs import (
    STEP_SUFFIXES,
    check_input,
    face_envelope,
    kept_cells,
    nearest_first,
    prompted_input,
    read_input,
    reuse_surfaces,
    source_name,
)
from csgpt.complete.model import LoadedModel, load_model
from csgpt.complete.sampling import Sample, decoding_threads, sample_completions
from csgpt.complete.settings import FIT_ROOM, DecodingConfig
from csgpt.complete.stepwise import grow_candidates
from csgpt.complete.verdict import CHECKS, Verdict, judge, judge_script
from csgpt.csg.aligned import bounding_box
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.shapes import box
from csgpt.csg.surfaces import AxisPlane, Plane, Surface
from csgpt.errors import CsgptError
from csgpt.script import Script, write_pair
from csgpt.script.reuse import input_sides

__all__ = ["STEP_SUFFIXES", "Candidate", "Completion", "DecodingConfig", "best_of", "complete", "read_input"]

DEFAULT_LIMITS = GrammarLimits()
FAILURES = {
    "parses": "did not parse or did not end",
    "cells_valid": "unbounded or empty cells",
    "overlap_free": "overlapping cells",
    "connected": "cells apart from the input",
    "reuse_used": "reuse surfaces left unused or built beside",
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
        cut_short: whether it ends after its last sound cell without the model writing the end
            (it stopped growing: time was up, its redraws or its room ran out); its
            ``log_prob`` then lacks the end marker's.
        follows: with a text, the share of what it says that this candidate has (the
            describer's reading); None without a text, when it did not pass, or when the
            describer reads nothing in the text.
        overhang: built on one face, how far (mm, where the part is) its cells reach past the
            face's footprint across its plane, 0.0 when it stays on the face
            (:mod:`csgpt.complete.footprint`); None otherwise, or when it did not pass.
        trimmed: how far (mm) the cells the model wrote reached past the face when they were
            cut back to it (:meth:`~csgpt.complete.footprint.Footprint.trim`: its ``script`` holds
            the cut cells, its ``text`` what the model wrote); None when they were not.
    """

    text: str
    log_prob: float
    tokens: int
    verdict: Verdict
    redraws: int = 0
    unjudged: int = 0
    cut_short: bool = False
    follows: float | None = None
    overhang: float | None = None
    trimmed: float | None = None

    @property
    def passed(self) -> bool:
        return self.verdict.passed

    @property
    def stays_on_face(self) -> bool:
        """Whether it is built on one face and stays on it (see :attr:`overhang`)."""
        return stays(self.overhang)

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
        input: the input part as prompted (named as in ``input_script``; a box shown a whole
            number of mm across has its planes where they are here).
        input_script: the input script the prompt was made of, with its reuse line.
        reuse: the surfaces the completion had to use.
        text: the text of the prompt, if any.
        candidates: every candidate, in sampling order.
        best: the best candidate that passed every check (see the module's docstring), or None.
        seconds: wall time of what the time limit covers: fitting the prompt, sampling and
            checks (reading and checking the input and loading the model excluded).
        settings: the decoding settings and the model folder.
        timings: seconds of each stage (``preparing``, fitting the prompt; ``sampling``, with
            the checks of each cell as it is written; ``checks``, those of the whole candidates).
        timed_out: whether the time limit stopped the search before every candidate was done.
        whole_input: the input as given when only the cells around the reuse surfaces, or the
            box of those under the faces built on, were prompted (``fit``: the whole was too
            long for the model), else None.
        frame: the frame the box was prompted in (:mod:`csgpt.complete.frame`), or None; the
            candidates are in it, :attr:`cells` mapped back.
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
    timed_out: bool = False
    whole_input: Script | None = None
    frame: Frame | None = None

    @property
    def part_input_cells(self) -> tuple[Cell, ...]:
        """The input's cells that the part is made of: all of them, prompted or left out."""
        return (self.whole_input or self.input).cells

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
        """The best completion's cells, where the part is (mapped back from the frame it was prompted in)."""
        cells = self._best().verdict.script.cells  # type: ignore[union-attr]
        return cells if self.frame is None else self.frame.back(cells)

    @cached_property
    def note(self) -> str | None:
        """What the best completion is, in the offline describer's words, placed against the whole
        input ("block on top"); None when none passed or the describer cannot read its cells.
        Read once: the CLI, the report and the page all ask for it."""
        if self.best is None:
            return None
        try:
            return describe(self.part_input_cells, self.cells)
        except CsgptError:  # a general cylinder, which the describer's reader refuses
            return None

    @property
    def checks(self) -> dict[str, bool]:
        """What was checked of the best candidate (empty when none passed)."""
        return dict(self.best.verdict.checks) if self.best else {}

    def _best(self) -> Candidate:
        if self.best is None:
            raise CsgptError(self.why_none())
        return self.best

    def completion_script(self) -> str:
        """The best completion written again after the input by the script writer, ending with a newline.

        Its cells are the model's, half-space for half-space; a surface the model defined and
        never used is left out, one equal to an input surface is that surface, and the new ones
        are numbered in order of use. (The model's own text is the best candidate's ``text``.)
        """
        best = self._best()
        if best.script is None:  # a passed candidate always reads; kept as written otherwise
            return best.text.rstrip("\n") + "\n"
        return write_pair(self.input.cells, best.script.cells)[1]

    def full_script(self) -> str:
        """The input followed by the best completion: one script that OpenMC runs.

        When only some of the input's cells were prompted, the input is the whole of it, written
        again with the completion so that the two name their surfaces alike.
        """
        if self.whole_input is not None:
            return "".join(write_pair(self.whole_input.cells, self.cells))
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
        late = ""
        if self.timed_out:
            limit = self.settings.get("time_limit")
            late = (
                f"the time limit ({limit:g} s) was reached before any candidate passed; "
                "give more time (--time-limit) or fewer candidates; "
            )
        return f"{late}none of the {n} candidates passed the checks: {listed}{example}"


def _judged(text: str, prompt: _Prompt, stopped: str | None) -> Verdict:
    """The checks' verdict on a candidate; one that stopped unfinished fails to parse, saying why it stopped."""
    if stopped is not None:
        return Verdict(None, {"parses": False}, (f"it stopped unfinished: {stopped}",))
    return judge(text, prompt.script, prompt.reuse, closed=prompt.closed, part=prompt.part)


def complete(
    source: Script | str | Path,
    reuse: Sequence[str] | None = None,
    text: str | None = None,
    model: LoadedModel | str | Path | None = None,
    config: DecodingConfig | None = None,
    *,
    constrained: bool = True,
    limits: GrammarLimits = DEFAULT_LIMITS,
    progress: ProgressCallback | None = None,
    fit: bool = False,
    on_faces: bool = False,
    **settings: Any,
) -> Completion:
    """Complete a partial part at the surfaces ``reuse``, optionally steered by ``text``.

    Args:
        source: the input (see :func:`read_input`).
        reuse: names of the input's surfaces the completion must use; None: the input's reuse line.
        text: what the completion should be ("boss on top"); None or blank for none.
        model: a loaded model, a model folder, or None for the default model (the text one when
            a text is given).
        config: the decoding settings (:class:`DecodingConfig`: candidates, temperature, tokens,
            seed, redraws, time limit, threads, stepwise); None for the defaults.
        constrained: decode under the script grammar (False only to measure what it buys).
        limits: the grammar's bounds on one completion.
        progress: called with a :class:`~csgpt.complete.budget.Progress` at each stage, and
            while sampling about twice a second with the candidates, their cells and the time left.
        fit: when the input leaves the completion fewer than
            :data:`~csgpt.complete.settings.FIT_ROOM` of the model's tokens, prompt less of it
            (see :func:`_fitted`): with ``on_faces``, the box of its cells under the faces when
            the faces are sides of that box, else as many of its cells around the reuse surfaces
            as leave that many tokens (:func:`~csgpt.complete.inputs.nearest_first`). A candidate
            is still checked against every cell of the input, and the part written is the whole
            input with the completion (:attr:`Completion.whole_input`). Off, a part too long
            for the model is refused.
        on_faces: build on the reuse surfaces as faces, from the side away from the input: no
            cell may take the input's side of a face (:func:`~csgpt.script.reuse.input_sides`;
            the top face of a plate is built on from above) but as a bound beyond another
            (:func:`~csgpt.script.reuse.off_side`: a stud on a plate up to the other studs' top).
            Off, a cell may lie beside the input under the surface, as in GEOUNED's training pairs
            (``csgpt evaluate`` keeps it off: the ground truth does that).
        **settings: fields of :class:`DecodingConfig` to replace (``num_candidates=4``, ``time_limit=10``).

    Returns:
        The completion; when the time limit stops the search, the most likely candidate that
        passed so far is its best (``timed_out`` says so), and :meth:`Completion.why_none`
        says why there is none.

    Raises:
        CsgptError: settings out of range (every one at once); bad input (unreadable script,
            undefined reuse surface, STEP that does not convert, cells unbounded, empty or
            overlapping); a missing or incompatible model, or a prompt too long for the model.
    """
    decoding = (config or DecodingConfig()).with_changes(**settings)
    decoding.check()
    say = progress or (lambda _: None)
    prompt = _prompt(source, reuse, (text or "").strip() or None, say)
    loaded = _model(model, prompt.text, say)
    deadline = Deadline(decoding.time_limit)  # fitting a large part's prompt takes seconds: they count
    if on_faces:
        prompt = replace(prompt, on_faces=True, closed=input_sides(prompt.script.cells, prompt.reuse))
    if fit:
        prompt = _fitted(prompt, loaded, say)
    if on_faces and prompt.whole is None:
        prompt = _turned(prompt, say)
    return _search(_Search(loaded, prompt, decoding, constrained, limits, say, deadline))


@dataclass(frozen=True)
class _Prompt:
    """The input as the model is prompted with it.

    Attributes:
        script: the input part as prompted (named as in ``input_script``).
        input_script: the input written in the script format, with its reuse line.
        reuse: the surfaces the completion must use.
        text: the text of the prompt, if any.
        whole: the whole input when ``script`` is only the cells around the reuse surfaces, or
            the box of those under the faces built on (see :func:`_fitted`), else None.
        part: then, the cells a candidate is checked against: the whole input's, in the frame
            of the prompt.
        frame: the frame the box is prompted in (:mod:`csgpt.complete.frame`), or None.
        on_faces: whether the completion is built on the reuse surfaces as faces (see :func:`complete`).
        closed: then, the half-spaces no cell of the completion may take.
    """

    script: Script
    input_script: str
    reuse: tuple[Surface, ...]
    text: str | None
    whole: Script | None = None
    part: tuple[Cell, ...] | None = None
    frame: Frame | None = None
    on_faces: bool = False
    closed: frozenset[Halfspace] = frozenset()


@dataclass(frozen=True)
class _Search:
    """What a search for a completion works with: the model, the prompt and the settings."""

    loaded: LoadedModel
    prompt: _Prompt
    decoding: DecodingConfig
    constrained: bool
    limits: GrammarLimits
    say: ProgressCallback
    deadline: Deadline


def _prompt(
    source: Script | str | Path, reuse: Sequence[str] | None, text: str | None, say: ProgressCallback
) -> _Prompt:
    """Read the input, write it again as the prompt and check it (see :mod:`csgpt.complete.inputs`)."""
    say(Progress("reading the input"))
    name = source_name(source)
    script = read_input(source)
    prompted, input_script = prompted_input(script, reuse_surfaces(script, reuse), name)
    say(Progress("checking the input"))
    check_input(prompted.cells, name)
    return _Prompt(prompted, input_script, tuple(s for s in prompted.reuse), text)


def _model(model: LoadedModel | str | Path | None, text: str | None, say: ProgressCallback) -> LoadedModel:
    """The model, loaded unless it is; one trained without texts is refused for a text."""
    say(Progress("loading the model"))
    loaded = model if isinstance(model, LoadedModel) else load_model(model, with_text=text is not None)
    if text is not None and not loaded.with_text:
        raise CsgptError(
            f"the model {loaded.folder} was trained without texts: leave out the text, or use a text model"
        )
    return loaded


def _fitted(prompt: _Prompt, loaded: LoadedModel, say: ProgressCallback) -> _Prompt:
    """The prompt made short enough to leave the completion
    :data:`~csgpt.complete.settings.FIT_ROOM` tokens, when the whole input leaves fewer, or made of
    the box below (only) when the input has tilted planes or is one box that the frame shows
    otherwise (:func:`_odd_box`); else as it is.

    Built on faces (``prompt.closed``) that are sides of the box of the cells under them, it is
    that box (:func:`~csgpt.complete.inputs.face_envelope`) in the model's frame (see
    :func:`_in_frame`): on a few of a real part's cells the model fills the part's own layer
    beside them, as GEOUNED's pairs do, and on a box it builds on the top face. Else it is as
    many of the input's cells around the reuse surfaces as leave the room. Either way ``whole``
    keeps the input and ``part`` its cells, which the candidates are checked against.
    """
    from csgpt.train.prompts import encode_prompt

    def room(p: _Prompt) -> int:
        return loaded.context_length - len(encode_prompt(loaded.tokenizer, p.input_script, p.text))

    whole, whole_room = prompt.script, room(prompt)
    if len(whole.cells) == 1:
        if not _odd_box(prompt):
            return prompt
        short = "the box is deeper below the face than the face is long, or not a whole number of mm deep or across"
    elif whole_room < FIT_ROOM:
        short = (
            f"the whole input leaves the completion {max(whole_room, 0)} of the model's {loaded.context_length} tokens"
        )
    elif _tilted(whole):
        short = "its cells have tilted planes, which the model has seldom seen in a prompt"
    else:
        return prompt

    def shown(part: Script) -> _Prompt:
        script, input_script = prompted_input(part, part.reuse, "<input>")
        return replace(
            prompt, script=script, input_script=input_script, reuse=tuple(script.reuse), whole=whole, part=whole.cells
        )

    envelope = face_envelope(whole, prompt.reuse, prompt.closed) if prompt.closed else None
    if envelope is not None and room(boxed := _in_frame(prompt, envelope)) >= FIT_ROOM:
        scale = boxed.frame.scale if boxed.frame else 1.0
        face = next(h for h in prompt.closed if h.surface == prompt.reuse[0])
        turned = "" if _on_top(face) else f", turned so that {_name(prompt, face.surface)} is its top"
        scaled = f", scaled by {scale:g}" if scale != 1 else ""
        say(Progress(f"prompting the box of the input's cells under the faces to build on{turned}{scaled}: {short}"))
        return boxed
    if whole_room >= FIT_ROOM:
        return prompt  # it fits: tilted planes are no reason to show fewer cells

    nearest = nearest_first(whole, prompt.reuse)  # the whole's own cells, before the prompt rewrites them
    best, lo, hi = None, 1, min(len(whole.cells) - 1, len(nearest))
    while lo <= hi:  # fewer cells, shorter prompt: the most that leave the room
        mid = (lo + hi) // 2
        if room(candidate := shown(kept_cells(whole, nearest[:mid]))) >= FIT_ROOM:
            best, lo = candidate, mid + 1
        else:
            hi = mid - 1
    if best is None:
        return prompt  # not even one cell leaves the room: sampling says the part is too large
    say(
        Progress(
            f"prompting {len(best.script.cells)} of the input's {len(whole.cells)} cells, those around the reuse "
            f"surfaces: {short}"
        )
    )
    return best


def _odd_box(prompt: _Prompt) -> bool:
    """Whether the input is one box, built on at one of its faces, that is shown otherwise in the
    model's frame (:func:`~csgpt.complete.frame.standing_box`): a post built on at its end, or a
    block of GEOUNED's decimals."""
    (cell,) = prompt.script.cells
    face = next((h for h in prompt.closed if h.surface == prompt.reuse[0]), None)
    if face is None or len(cell.halfspaces) != 6 or not all(isinstance(s, AxisPlane) for s in cell.surfaces):
        return False
    scale = face_scale(cell, face)
    shown = whole_sides(standing_box(cell, face, scale), face, scale, prompt.reuse)
    return bounding_box([shown]) != bounding_box([cell])


def _tilted(script: Script) -> bool:
    """Whether a cell of the script has a tilted plane (GEOUNED cuts chamfered parts with them)."""
    return any(isinstance(h.surface, Plane) for c in script.cells for h in c.halfspaces)


def _in_frame(prompt: _Prompt, envelope: Script) -> _Prompt:
    """The prompt of the box that stands for the input, in the frame of the first face to build on
    (:func:`~csgpt.complete.frame.face_frame`); checked against the whole input in that frame.

    The box is shown a whole number of mm deep and across (:func:`~csgpt.complete.frame.standing_box`,
    :func:`~csgpt.complete.frame.whole_sides`), while the names of the completion mean the sides
    of the face as they are: a cell the model writes flush with a side shown at 32 is flush with the
    part's side at 31.739988, and it is checked so.
    """
    (envelope_box,) = envelope.cells
    face = next(h for h in prompt.closed if h.surface == prompt.reuse[0])
    scale, axis = face_scale(envelope_box, face), getattr(face.surface, "axis", None)
    parallel = any(isinstance(s, AxisPlane) and s.axis == axis for s in prompt.reuse[1:])
    meant = envelope_box if parallel else standing_box(envelope_box, face, scale)  # both faces stay its sides
    shown = whole_sides(meant, face, scale, prompt.reuse)
    return _framed(prompt, face_frame(shown, face, prompt.script.cells, scale), [meant], shown_as=[shown])


def _turned(prompt: _Prompt, say: ProgressCallback) -> _Prompt:
    """The whole input turned so that the first face to build on is its top, when it is another
    outer face of the part (a bottom or a side: built on as it is, the model would have to write
    coordinates below zero, or build sideways, as it was never trained to); else as it is."""
    face = next((h for h in prompt.closed if h.surface == prompt.reuse[0]), None)
    if face is None or not isinstance(face.surface, AxisPlane):
        return prompt
    axis, top = face.surface.axis, face.sense < 0
    lo, hi = bounding_box(prompt.script.cells)
    if _on_top(face) or face.surface.offset != (hi if top else lo)[axis]:
        return prompt  # a top face, or a face inside the part
    frame = face_frame(box(tuple(lo), tuple(hi)), face, prompt.script.cells, scale=1.0)
    say(Progress(f"prompting the input turned so that {_name(prompt, prompt.reuse[0])} is its top"))
    return _framed(prompt, frame, prompt.script.cells)


def _on_top(face: Halfspace) -> bool:
    """Whether the face is a top face: a z plane with the input below it."""
    return isinstance(face.surface, AxisPlane) and face.surface.axis == 2 and face.sense < 0


def _framed(prompt: _Prompt, frame: Frame, cells: Sequence[Cell], shown_as: Sequence[Cell] | None = None) -> _Prompt:
    """The prompt of ``cells`` (the input's, or a box that stands for it) in ``frame``, their planes
    in x, y, z order as the training parts wrote them, checked against the whole input in the frame.

    With ``shown_as`` (cells of the same planes at other offsets), the model is shown those, and
    the names of its completion mean the planes of ``cells``.
    """
    reuse = tuple(frame.image(s) for s in prompt.reuse)

    def written(some: Sequence[Cell]) -> tuple[Script, str]:
        return prompted_input(Script(tuple(in_axis_order(c) for c in frame.into(some)), reuse), reuse, "<input>")

    script, input_script = written(cells)
    if shown_as is not None:
        shown, input_script = written(shown_as)
        assert [type(s) for s in shown.names.values()] == [type(s) for s in script.names.values()]
    return replace(
        prompt,
        script=script,
        input_script=input_script,
        reuse=tuple(script.reuse),
        whole=prompt.script,
        part=frame.inside,
        frame=frame,
        closed=input_sides(frame.inside, tuple(script.reuse)),
    )


def _name(prompt: _Prompt, surface: Surface) -> str:
    """The surface's name in the prompt's input."""
    return {s: n for n, s in prompt.script.names.items()}.get(surface, "the first face")


def _search(search: _Search) -> Completion:
    """Sample the candidates and check them, within the time limit; the most likely that passed is the best."""
    prompt, decoding, say, deadline = search.prompt, search.decoding, search.say, search.deadline
    start = time.perf_counter()
    preparing = deadline.elapsed  # the prompt's fitting, since the deadline began
    scores = None if prompt.text is None else _TextScores(prompt.script, prompt.text)
    face = footprint(prompt.part or prompt.script.cells, prompt.closed) if prompt.on_faces else None
    with decoding_threads(decoding.threads):
        samples = _sample(search, scores, face)
    timed_out = deadline.expired
    say(Progress("checking the candidates", seconds_left=deadline.left, time_limit=deadline.seconds))
    checking = time.perf_counter()
    candidates = _check_candidates(samples, prompt, deadline)
    timings = {"preparing": preparing, "sampling": checking - start, "checks": time.perf_counter() - checking}
    if face is not None:  # first, so that the text is read in the cells cut back to the face
        scale = prompt.frame.scale if prompt.frame is not None else 1.0
        candidates = [_on_face(c, face, scale, prompt, cut=not deadline.expired) for c in candidates]
    if scores is not None:
        candidates = [_with_following(c, scores) for c in candidates]
    best = best_of(candidates)
    return Completion(
        prompt.script,
        prompt.input_script,
        prompt.reuse,
        prompt.text,
        tuple(candidates),
        best,
        deadline.elapsed,
        {
            "model": str(search.loaded.folder),
            **decoding.to_dict(),
            "constrained": search.constrained,
            "on_faces": prompt.on_faces,
        },
        timings,
        timed_out,
        prompt.whole,
        prompt.frame,
    )


def best_of(candidates: Sequence[Candidate]) -> Candidate | None:
    """The candidate that passed with most of what the text says (:attr:`Candidate.follows`), then
    one that stays on the face it is built on (:attr:`Candidate.stays_on_face`), then the most likely."""
    passed = [c for c in candidates if c.passed]
    return max(passed, key=lambda c: (c.follows or 0.0, c.stays_on_face, c.log_prob)) if passed else None


class _TextScores:
    """The share of a text that cells completing the input have, each set of cells scored once
    (the search asks of the candidates that end, the choice of those that pass: the same ones)."""

    def __init__(self, context: Script, text: str) -> None:
        self.context, self.text = context, text
        self.readable = bool(read_text(text).features)
        self._scores: dict[tuple[Cell, ...], float | None] = {}

    def __call__(self, cells: tuple[Cell, ...]) -> float | None:
        if cells not in self._scores:
            self._scores[cells] = text_following_cells(self.context.cells, cells, self.text)["score"]
        return self._scores[cells]


def _unbeaten(scores: _TextScores | None, face: Footprint | None) -> Callable[[tuple[Cell, ...]], bool] | None:
    """Which ended candidates only a likelier one could beat (see :func:`best_of`).

    One that has all the text says, when there is a text the describer reads, and that stays on
    the face, or does once cut back to it, when it is built on one; every one when neither
    applies (None).
    """
    has_text = _has_text(scores)
    if has_text is None and face is None:
        return None
    return lambda cells: (has_text is None or has_text(cells)) and (face is None or face.fits(cells))


def _has_text(scores: _TextScores | None) -> Callable[[tuple[Cell, ...]], bool] | None:
    """Whether cells have all the text says, when there is a text the describer reads (else None).

    The search settles for such a candidate, once it has waited long enough, though it does not
    stay on the face (:data:`~csgpt.complete.stepwise.PATIENCE`).
    """
    if scores is None or not scores.readable:
        return None
    return lambda cells: scores(cells) == 1.0


def _on_face(candidate: Candidate, face: Footprint, scale: float, prompt: _Prompt, cut: bool) -> Candidate:
    """The candidate with how far it reaches past the face, when it passed: in mm where the part
    is (the candidate is in the prompt's frame, ``scale`` times the part). With ``cut`` (time is
    not up: the cut cells are checked again), one that reaches past is cut back to the face
    where the cut cells stay on it and pass the checks."""
    if not candidate.passed or candidate.script is None:
        return candidate
    reach = face.overhang(candidate.script.cells)
    measured = replace(candidate, overhang=None if reach is None else reach / scale)
    if not cut or reach is None or stays(reach):
        return measured
    cells = face.trim(candidate.script.cells)
    if cells is None or not face.holds(cells):
        return measured
    verdict = judge_script(
        _with_names(candidate.script, cells), prompt.script, prompt.reuse, prompt.closed, prompt.part
    )
    if not verdict.passed:
        return measured
    return replace(candidate, verdict=verdict, overhang=0.0, trimmed=reach / scale)


def _with_names(script: Script, cells: tuple[Cell, ...]) -> Script:
    """``script`` with other cells, a surface of theirs it does not name (a face's edge the
    prompt did not show) named after the others."""
    names = dict(script.names)
    named = set(names.values())
    number = max((int(n[1:]) for n in names if n[1:].isdigit()), default=0)
    for cell in cells:
        for h in cell.halfspaces:
            if h.surface not in named:
                number += 1
                names[f"S{number}"] = h.surface
                named.add(h.surface)
    return replace(script, cells=cells, names=MappingProxyType(names))


def _with_following(candidate: Candidate, scores: _TextScores) -> Candidate:
    """The candidate with how much of the text it has, when it passed."""
    if not candidate.passed or candidate.script is None:
        return candidate
    return replace(candidate, follows=scores(tuple(candidate.script.cells)))


# Each candidate, why it stopped unfinished (None: it is whole), its cells drawn again, how many of
# those the checks could not judge, and whether it ends after its last sound cell without its end.
_Sampled = tuple[Sample, str | None, int, int, bool]


def _sample(search: _Search, scores: _TextScores | None, face: Footprint | None) -> list[_Sampled]:
    """Sample the candidates: grown cell by cell (``decoding.stepwise``) or whole, until done or time is up."""
    from csgpt.train.prompts import encode_prompt

    loaded, prompt, decoding, say, deadline = search.loaded, search.prompt, search.decoding, search.say, search.deadline
    prompt_ids = encode_prompt(loaded.tokenizer, prompt.input_script, prompt.text)
    grammar = (
        loaded.grammar(len(prompt.script.names), len(prompt.script.cells), search.limits)
        if search.constrained
        else None
    )
    count = 1 if decoding.temperature == 0 else decoding.num_candidates
    say(Progress("sampling", candidates=count, seconds_left=deadline.left, time_limit=deadline.seconds))
    common: dict[str, Any] = {
        "num": decoding.num_candidates,
        "temperature": decoding.temperature,
        "max_new_tokens": decoding.max_new_tokens,
        "seed": decoding.seed,
        "grammar": grammar,
        "deadline": deadline,
    }
    if decoding.stepwise:
        grown = grow_candidates(
            loaded,
            prompt_ids,
            prompt.script,
            prompt.reuse,
            redraws=decoding.redraws,
            progress=say,
            unbeaten=_unbeaten(scores, face),
            enough=_has_text(scores),
            closed=prompt.closed,
            part=prompt.part,
            **common,
        )
        return [(g.sample, None if g.whole else g.gave_up, g.redraws, g.unjudged, g.cut_short) for g in grown]

    def tick() -> None:
        say(Progress("sampling whole", candidates=count, seconds_left=deadline.left, time_limit=deadline.seconds))

    sampled = sample_completions(loaded, prompt_ids, tick=tick, **common)
    limit = f"the time limit of {deadline.seconds:g} s was reached before it ended"
    return [
        (s, None if s.finished else limit if s.late else "it did not end within the token limit", 0, 0, False)
        for s in sampled
    ]


def _check_candidates(samples: Sequence[_Sampled], prompt: _Prompt, deadline: Deadline) -> list[Candidate]:
    """Check the candidates, the whole ones first and the most likely of those first.

    Past the deadline, once one has passed, the others are left unchecked (they fail, saying so):
    a candidate grown cell by cell that ended has passed every check of its cells already.
    """
    order = sorted(range(len(samples)), key=lambda i: (samples[i][1] is not None, -samples[i][0].log_prob))
    verdicts: dict[int, Verdict] = {}
    for i in order:
        sample, stopped, *_ = samples[i]
        if deadline.expired and any(v.passed for v in verdicts.values()) and stopped is None:
            verdicts[i] = Verdict(None, {"parses": False}, ("not checked: the time limit was reached",))
        else:
            verdicts[i] = _judged(sample.text, prompt, stopped)
    return [
        Candidate(s.text, s.log_prob, s.tokens, verdicts[i], drawn_again, unjudged, cut_short)
        for i, (s, _, drawn_again, unjudged, cut_short) in enumerate(samples)
    ]
