"""Editing a whole part by an instruction: the cells to remove, then the cells to add, each checked.

The part (a script or a STEP file) is moved to the origin and written in the script format, then
``# edit: <instruction>`` (:mod:`csgpt.script.edits`), as the edit model saw its training parts.
The search has two stages, under one time limit:

1. **What to remove or change.** The model writes first lines for the candidates: remove lines
   (``# remove: C2 C5``), under a grammar that allows only the part's cell names, or change lines
   (``# change: S7 S16``), only the part's surface names. Where it would end its answer after a
   remove line (the end is its most likely next token), that candidate removes and adds nothing more.
2. **What to add, or the new numbers.** Each other remove line is grown on cell by cell, as a
   completion is (:func:`csgpt.complete.stepwise.grow_candidates`), against the cells the line
   keeps. Under a change line, the grammar writes each named surface again with its old numbers and
   leaves the model only the steps (``z0=10.0 + 5.0``).

Every candidate's answer is then checked whole (:func:`csgpt.edit.checks.judge_edit`). Of those that
passed, the ones that agree with more of what the instruction says come first (they edit at the
places it names, :mod:`csgpt.edit.places`, and change the part the way its words do,
:mod:`csgpt.edit.directions`), then the most likely; the cells after it are moved back to the part's frame.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from csgpt.complete.budget import Deadline, Progress, ProgressCallback
from csgpt.complete.grammar import GrammarLimits, number_rules, quoted
from csgpt.complete.inputs import check_input, read_input, source_name
from csgpt.complete.model import LoadedModel, load_model
from csgpt.complete.sampling import MIN_CELL_TOKENS, Sample, decoding_threads, sample_completions
from csgpt.complete.settings import DecodingConfig
from csgpt.complete.stepwise import grow_candidates
from csgpt.csg.aligned import bounding_box
from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import parameters
from csgpt.dataset.canonical import shifted
from csgpt.edit.checks import EditVerdict, judge_edit
from csgpt.edit.directions import agreements, said_moves, said_volume_change
from csgpt.edit.places import Place, in_prompt_frame, named_places, names_at, places_edited, position_axis
from csgpt.edit.steps import NO_NUMBERS, Numbers, instruction_numbers, steps_for
from csgpt.errors import CsgptError
from csgpt.script import Script, read_script, write_script
from csgpt.script.edits import (
    CHANGE_PREFIX,
    EDIT_PROMPT_FORMAT,
    REMOVE_PREFIX,
    edit_prompt,
    kept_context,
    read_change_line,
    read_remove_line,
)
from csgpt.script.writer import format_number

__all__ = ["EditCandidate", "EditResult", "default_edit_model_dir", "edit"]

DEFAULT_LIMITS = GrammarLimits()
FIRST_LINE_TOKENS = 96
"""The most tokens a remove or change line may take (a part of 100 cells named one by one)."""
CHANGE_LINE_TOKENS = 48
"""The most tokens a changed surface's line may take."""


def default_edit_model_dir() -> Path:
    """The edit model that ships in the package."""
    return Path(__file__).resolve().parent.parent / "models" / "edit"


@dataclass(frozen=True)
class EditCandidate:
    """One answer and what the checks said of it.

    Attributes:
        text: the answer as the model wrote it: the remove line, then the added cells (or the change
            line, then the changed surfaces).
        log_prob: the model's log-probability of it.
        verdict: the checks' findings.
        stopped: why it stopped unfinished, when it did (it then fails).
        line_log_prob: that of its first line (and, for an answer of a remove line alone, of its end).
        tokens: the tokens of what it writes after the line.
    """

    text: str
    log_prob: float
    verdict: EditVerdict
    stopped: str | None = None
    line_log_prob: float = 0.0
    tokens: int = 0

    @property
    def passed(self) -> bool:
        return self.stopped is None and self.verdict.passed


@dataclass(frozen=True)
class EditResult:
    """An edit's outcome.

    Attributes:
        instruction: the instruction.
        before: the part as prompted (at the origin, named as in ``before_script``).
        before_script: the part written in the script format.
        shift: what moves the part from its own frame to the prompt's (the corner of its box to the origin).
        candidates: every answer, checked.
        best: the most likely answer that passed, if any.
        seconds: the time of the search.
        timed_out: whether the time limit stopped it.
        settings: the decoding settings and the model.
    """

    instruction: str
    before: Script
    before_script: str
    shift: tuple[float, ...]
    candidates: tuple[EditCandidate, ...]
    best: EditCandidate | None
    seconds: float
    timed_out: bool
    settings: dict[str, Any]

    @property
    def passed(self) -> bool:
        return self.best is not None

    def _answer(self) -> Any:
        if self.best is None or self.best.verdict.answer is None:
            raise CsgptError(f"no edit passed the checks: {self.why_none()}")
        return self.best.verdict.answer

    @property
    def removed(self) -> tuple[str, ...]:
        """The names (in ``before_script``) of the cells the edit removed."""
        return tuple(f"C{i + 1}" for i in self._answer().removed)

    @property
    def changed(self) -> tuple[str, ...]:
        """The names (in ``before_script``) of the surfaces the edit gave new numbers (none for a removal)."""
        names: tuple[str, ...] = self._answer().changed
        return names

    @property
    def cells(self) -> tuple[Cell, ...]:
        """The part after the edit, in the prompt's frame: the kept cells, then the added ones."""
        cells: tuple[Cell, ...] = self._answer().cells
        return cells

    @property
    def added(self) -> tuple[Cell, ...]:
        cells: tuple[Cell, ...] = self._answer().added.cells
        return cells

    @property
    def kept(self) -> tuple[Cell, ...]:
        cells: tuple[Cell, ...] = self._answer().kept.cells
        return cells

    def own_frame(self, cells: Sequence[Cell]) -> tuple[Cell, ...]:
        """Cells of the prompt's frame moved back to the input's own frame."""
        return shifted(cells, [-x for x in self.shift])

    def after_script(self, own_frame: bool = True) -> str:
        """The part after the edit as a script, in the input's own frame (or the prompt's)."""
        return write_script(self.own_frame(self.cells) if own_frame else self.cells)

    def why_none(self) -> str:
        """Why no answer passed ("" when one did)."""
        if self.best is not None:
            return ""
        if not self.candidates:
            return "no answer was written before the time limit; give more time (--time-limit)"
        first = max(self.candidates, key=lambda c: c.log_prob)
        why = first.stopped or "; ".join(first.verdict.problems) or "it failed the checks"
        late = "the time limit was reached; " if self.timed_out else ""
        return f"{late}none of the {len(self.candidates)} answers passed, the most likely because {why}"


def edit(
    source: Script | str | Path,
    instruction: str,
    model: LoadedModel | str | Path | None = None,
    config: DecodingConfig | None = None,
    *,
    limits: GrammarLimits = DEFAULT_LIMITS,
    progress: ProgressCallback | None = None,
    **settings: Any,
) -> EditResult:
    """Edit a part by an instruction ("make the plate 3 mm thicker").

    Args:
        source: the part: a script (text, file or :class:`~csgpt.script.Script`) or a STEP file.
        instruction: what to change, in words, on one line.
        model: a loaded edit model, its folder, or None for the one that ships.
        config: the decoding settings (:class:`~csgpt.complete.settings.DecodingConfig`).
        limits: the grammar's bounds on the cells added.
        progress: called at each stage and while sampling.
        **settings: fields of the decoding settings to replace (``num_candidates=4``).

    Raises:
        CsgptError: bad settings or instruction, a part that does not read or is not valid, a
            missing model, or a prompt too long for the model.
    """
    decoding = (config or DecodingConfig()).with_changes(**settings)
    decoding.check()
    say = progress or (lambda _: None)
    say(Progress("reading the part"))
    name = source_name(source)
    part = read_input(source)
    if not part.cells:
        raise CsgptError(f"{name} has no cells: there is nothing to edit")
    check_input(part.cells, name)
    lo, _ = bounding_box(part.cells)
    shift = tuple(-x for x in lo)
    before_script = write_script(shifted(part.cells, shift))
    before = read_script(before_script)
    said = in_prompt_frame(instruction, shift)  # its places, like the part, moved to the prompt's frame
    prompt = edit_prompt(before_script, said)  # refuses a blank or multi-line instruction
    say(Progress("loading the model"))
    loaded = model if isinstance(model, LoadedModel) else load_model(model or default_edit_model_dir())
    _check_prompt_format(loaded)
    start = time.perf_counter()
    deadline = Deadline(decoding.time_limit)
    with decoding_threads(decoding.threads):
        candidates = _search(loaded, prompt, before, said, decoding, limits, deadline, say)
    passed = [c for c in candidates if c.passed]
    held = _Said.of(said)
    best = max(passed, key=lambda c: _preference(c, before, held)) if passed else None
    return EditResult(
        instruction.strip(),
        before,
        before_script,
        shift,
        tuple(candidates),
        best,
        time.perf_counter() - start,
        deadline.expired,
        {"model": str(loaded.folder), **decoding.to_dict()},
    )


def _check_prompt_format(loaded: LoadedModel) -> None:
    """Refuse a model whose card says it was evaluated with edit prompts of another layout than this csgpt writes.

    A model trained outside the recipe has no such line in its card and is taken as it is.
    """
    found = loaded.card.get("edit_prompt_format")
    if found is not None and found != EDIT_PROMPT_FORMAT:
        raise CsgptError(
            f"the edit model {loaded.folder} was made for edit prompts of format {found}, and this csgpt writes "
            f"format {EDIT_PROMPT_FORMAT}: make it again with scripts/train-edit-model.sh"
        )


@dataclass(frozen=True)
class _Said:
    """What an instruction says that an answer can be held to, read once: its places, which way its words
    change the part's volume, and the signed axes of its moves."""

    places: tuple[Place, ...]
    volume_change: int
    moves: tuple[tuple[int, int], ...]

    @classmethod
    def of(cls, instruction: str) -> _Said:
        return cls(named_places(instruction), said_volume_change(instruction), said_moves(instruction))


def _preference(candidate: EditCandidate, before: Script, said: _Said) -> tuple[int, int, float, float]:
    """How the answers that passed are ranked: those that edit at more of the places the instruction
    names first (:mod:`csgpt.edit.places`: an edit elsewhere is wrong whatever else it does),
    then those that change the part more the way its words say (:mod:`csgpt.edit.directions`), then
    the most likely remove (or change) line, then the most likely cells per token.

    The line is the edit's decision (which cells the instruction names); ranked by the whole
    answer's probability instead, an answer that adds one cell beats one that rebuilds the part as
    asked, only because it is shorter.
    """
    answer = candidate.verdict.answer
    assert answer is not None, "only answers that passed are ranked, and each has read"
    at = places_edited(answer, before, said.places)
    agree = agreements(answer, before, said.volume_change, said.moves)
    added = candidate.log_prob - candidate.line_log_prob
    return at, agree, candidate.line_log_prob, added / max(1, candidate.tokens)


def _ascending(rule: str, names: Sequence[str]) -> list[str]:
    """Rules for ``rule``: some of ``names``, in their order, each once, a space between."""
    rules = [f"{rule} ::= " + " | ".join(f"{quoted(name)} {rule}{k}" for k, name in enumerate(names))]
    for k in range(len(names)):
        more = " | ".join(f'" {names[j]}" {rule}{j}' for j in range(k + 1, len(names)))
        rules.append(f"{rule}{k} ::= ({more})?" if more else f'{rule}{k} ::= ""')
    return rules


def _first_line_grammar(cells: Sequence[str], surfaces: Sequence[str]) -> str:
    """The grammar of an answer's first line: a remove line (``none``, or some of ``cells``, ascending, each
    once) or a change line naming some of ``surfaces`` (ascending, each once; none: no change line)."""
    rules = [
        "root ::= remove | change" if surfaces else "root ::= remove",
        f'remove ::= "{REMOVE_PREFIX} " ("none"{" | cells" if cells else ""}) "\\n"',
        *(_ascending("cells", cells) if cells else []),
    ]
    if surfaces:
        rules += [f'change ::= "{CHANGE_PREFIX} " surfaces "\\n"', *_ascending("surfaces", surfaces)]
    return "\n".join(rules) + "\n"


def _change_grammar(part: Script, names: Sequence[str], limits: GrammarLimits, numbers: Numbers = NO_NUMBERS) -> str:
    """The grammar of what follows a change line naming ``names``: each surface again, its old numbers
    written, the model choosing only which of them move (one at least: a surface named is a surface
    changed), which way and by how much: by a step the instruction's ``numbers`` make
    (:func:`csgpt.edit.steps.steps_for`), or by any where it has none."""
    rules = ["root ::= " + " ".join(f"line{k}" for k in range(len(names))), *number_rules(limits)]
    rules += ['move ::= " + " integer "." fraction | " - " integer "." fraction', 'step ::= "" | move']
    for k, name in enumerate(names):
        surface = part.names[name]
        same, moved, either = [], [], []
        for i, (key, v) in enumerate(parameters(surface).items()):
            old = quoted(f"{key}={format_number(v)}")
            sizes = " | ".join(quoted(size) for size in steps_for(numbers, v, position_axis(key)))
            move = f"move{k}x{i}" if sizes else "move"
            if sizes:
                rules += [f'{move} ::= " + " ({sizes}) | " - " ({sizes})', f'step{k}x{i} ::= "" | {move}']
            same.append(old)
            moved.append(f"{old} {move}")
            either.append(f"{old} {f'step{k}x{i}' if sizes else 'step'}")
        # the first number that moves is number i: those before it stay, those after it may move
        ways = [' ", " '.join([*same[:i], moved[i], *either[i + 1 :]]) for i in range(len(moved))]
        head = quoted(f"{name} = openmc.{type(surface).__name__}(")
        rules.append(f'line{k} ::= {head} ({" | ".join(f"({w})" for w in ways)}) ")\\n"')
    return "\n".join(rules) + "\n"


def _search(
    loaded: LoadedModel,
    prompt: str,
    before: Script,
    said: str,
    decoding: DecodingConfig,
    limits: GrammarLimits,
    deadline: Deadline,
    say: ProgressCallback,
) -> list[EditCandidate]:
    """Every answer, checked: the first lines, then what each adds or changes (a change's steps made of the
    numbers the instruction ``said`` holds).

    Where the instruction names places and no answer that passed edits at one, the search goes back
    once for more first lines, naming only the cells and surfaces at those places.
    """
    from csgpt.train.prompts import encode_prompt

    prompt_ids = encode_prompt(loaded.tokenizer, prompt)
    if len(prompt_ids) + MIN_CELL_TOKENS > loaded.context_length:
        raise CsgptError(
            f"the part is {len(prompt_ids)} tokens as a prompt and the edit model reads at most "
            f"{loaded.context_length} (with room for its answer): it edits parts of up to about 14 cells, and "
            f"this one has {len(before.cells)}"
        )
    surfaces = sorted(before.names, key=lambda n: int(n[1:]))
    cells = [f"C{i}" for i in range(1, len(before.cells) + 1)]
    lines = _first_lines(loaded, prompt_ids, cells, surfaces, decoding, deadline, say)
    answers = _Answers(loaded, prompt_ids, before, instruction_numbers(said), decoding, limits, deadline, say)
    candidates = answers.of(lines)
    places = named_places(said)
    if (
        places
        and not deadline.expired
        and not any(
            c.passed and c.verdict.answer and places_edited(c.verdict.answer, before, places) for c in candidates
        )
    ):
        cells, surfaces = names_at(before, places)
        tried = {head for head, _, _ in lines}
        more = _first_lines(loaded, prompt_ids, cells, surfaces, decoding, deadline, say)
        candidates += answers.of([line for line in more if line[0] not in tried])
    return candidates


@dataclass(frozen=True)
class _Answers:
    """What the search needs to grow first lines into answers."""

    loaded: LoadedModel
    prompt_ids: Sequence[int]
    before: Script
    numbers: Numbers
    decoding: DecodingConfig
    limits: GrammarLimits
    deadline: Deadline
    say: ProgressCallback

    def of(self, lines: Sequence[tuple[str, Sample, int]]) -> list[EditCandidate]:
        """The answers that grow from each first line (with its sample and how many candidates drew it), checked."""
        loaded, before, decoding, deadline, say = self.loaded, self.before, self.decoding, self.deadline, self.say
        candidates: list[EditCandidate] = []
        for head, sample, count in lines:
            if deadline.expired:
                break
            ids = [*self.prompt_ids, *sample.ids]
            line_log_prob = sum(sample.log_probs)
            if head.startswith(CHANGE_PREFIX):
                candidates += _changes(
                    loaded, ids, head, line_log_prob, count, before, self.numbers, decoding, self.limits, deadline, say
                )
                continue
            if sample.finished:  # the model ends its answer after the remove line
                lp = sample.log_prob
                candidates.append(EditCandidate(head, lp, judge_edit(head, before), line_log_prob=lp))
                continue
            kept = kept_context(before, read_remove_line(head, len(before.cells)))
            say(
                Progress(
                    f"adding cells after '{head.strip()}'", seconds_left=deadline.left, time_limit=deadline.seconds
                )
            )
            grown = grow_candidates(
                loaded,
                ids,
                kept,
                (),
                num=count,
                temperature=decoding.temperature,
                max_new_tokens=max(1, decoding.max_new_tokens - len(sample.ids)),
                seed=decoding.seed,
                grammar=loaded.grammar(len(before.names), len(before.cells), self.limits),
                redraws=decoding.redraws,
                deadline=deadline,
                progress=say,
            )
            for g in grown:
                text = head + g.sample.text
                stopped = None if g.whole else g.gave_up
                verdict = judge_edit(text, before) if stopped is None else EditVerdict(None, {"parses": False})
                log_prob = line_log_prob + g.sample.log_prob
                candidates.append(EditCandidate(text, log_prob, verdict, stopped, line_log_prob, g.sample.tokens))
        return candidates


def _changes(
    loaded: LoadedModel,
    ids: Sequence[int],
    head: str,
    line_log_prob: float,
    count: int,
    before: Script,
    numbers: Numbers,
    decoding: DecodingConfig,
    limits: GrammarLimits,
    deadline: Deadline,
    say: ProgressCallback,
) -> list[EditCandidate]:
    """The answers under one change line: the greedy one and ``count`` samples of the named surfaces' new
    numbers, each checked."""
    try:
        names = read_change_line(head, before)
    except CsgptError as e:  # a surface named twice: the grammar of the line allows it
        return [EditCandidate(head, line_log_prob, EditVerdict(None, {"parses": False}), str(e), line_log_prob)]
    say(Progress(f"changing {' '.join(names)}", seconds_left=deadline.left, time_limit=deadline.seconds))
    grammar = loaded.compiler.compile_grammar(_change_grammar(before, names, limits, numbers))
    # The greedy answer first: the most likely step of each number, so that several surfaces moved
    # together (a plate's top and the bosses on it) move alike; then the sampled ones.
    draws = [(0.0, 1)] + ([(decoding.temperature, count)] if decoding.temperature > 0 else [])
    samples = [
        s
        for temperature, num in draws
        for s in sample_completions(
            loaded,
            ids,
            num=num,
            temperature=temperature,
            max_new_tokens=CHANGE_LINE_TOKENS * len(names),
            seed=decoding.seed,
            grammar=grammar,
            deadline=deadline,
        )
    ]
    found = []
    for s in samples:
        text = head + s.text
        stopped = None if s.finished else "it did not end within the token limit or the time limit"
        verdict = judge_edit(text, before) if stopped is None else EditVerdict(None, {"parses": False})
        found.append(EditCandidate(text, line_log_prob + s.log_prob, verdict, stopped, line_log_prob, len(s.ids)))
    # A step's sign is what the model gets wrong most: its greedy answer is tried the other way round
    # too, scored by the model, and the instruction's words choose between them (see _preference).
    if samples and samples[0].finished:
        other = _STEP_SIGN.sub(lambda m: " - " if m[1] == "+" else " + ", samples[0].text)
        log_prob, tokens = _answer_log_prob(loaded, ids, other)
        text = head + other
        found.append(
            EditCandidate(text, line_log_prob + log_prob, judge_edit(text, before), None, line_log_prob, tokens)
        )
    return found


_STEP_SIGN = re.compile(r" ([+-]) ")
"""The sign of a step in a changed surface's line (``10.0 + 5.0``; a negative number has no space after its sign)."""


def _answer_log_prob(loaded: LoadedModel, ids: Sequence[int], text: str) -> tuple[float, int]:
    """The model's log-probability of ``text``, then its end, after ``ids``; and how many tokens that is."""
    import torch

    tokens = [*loaded.tokenizer(text, add_special_tokens=False)["input_ids"], loaded.tokenizer.eos_token_id]
    with torch.inference_mode():
        logits = loaded.model(torch.tensor([[*ids, *tokens]])).logits[0, len(ids) - 1 : -1].float()
    picked = torch.log_softmax(logits, dim=-1).gather(1, torch.tensor(tokens)[:, None])
    return float(picked.sum()), len(tokens)


def _first_lines(
    loaded: LoadedModel,
    prompt_ids: Sequence[int],
    cells: Sequence[str],
    surfaces: Sequence[str],
    decoding: DecodingConfig,
    deadline: Deadline,
    say: ProgressCallback,
) -> list[tuple[str, Sample, int]]:
    """The distinct first lines sampled (remove lines of some of ``cells``, change lines of some of
    ``surfaces``), each with its sample and how many candidates drew it, the most likely first.

    A remove line's sample counts as finished when the model would more likely end its answer after
    it than not.
    """

    def tick() -> None:
        say(Progress("choosing what to remove or change", seconds_left=deadline.left, time_limit=deadline.seconds))

    tick()
    grammar = loaded.compiler.compile_grammar(_first_line_grammar(cells, surfaces))
    samples = sample_completions(
        loaded,
        prompt_ids,
        num=decoding.num_candidates,
        temperature=decoding.temperature,
        max_new_tokens=FIRST_LINE_TOKENS,
        seed=decoding.seed,
        grammar=grammar,
        deadline=deadline,
        tick=tick,
    )
    counts: dict[str, int] = {}
    first: dict[str, Sample] = {}
    for s in samples:
        if not s.finished:
            continue  # cut by the deadline or the token limit
        counts[s.text] = counts.get(s.text, 0) + 1
        first.setdefault(s.text, s)
    lines = []
    for text in sorted(counts, key=lambda t: -sum(first[t].log_probs)):
        s = first[text]
        if text.startswith(CHANGE_PREFIX):
            lines.append((text, s, counts[text]))
            continue
        end = _end_log_prob(loaded, [*prompt_ids, *s.ids])
        lines.append((text, Sample(s.ids, s.pieces, s.log_probs, end, end > math.log(0.5)), counts[text]))
    return lines


def _end_log_prob(loaded: LoadedModel, ids: Sequence[int]) -> float:
    """The model's log-probability that its answer ends after ``ids``.

    The sampling's own figure for the end marker is no use here: the remove line's grammar allows
    nothing else after the line, so the end is forced, and its log-probability there reads 0
    (see :mod:`csgpt.complete.sampling`).
    """
    import torch

    with torch.inference_mode():
        logits = loaded.model(torch.tensor([list(ids)])).logits[0, -1].float()
    return float(torch.log_softmax(logits, dim=-1)[loaded.tokenizer.eos_token_id])
