"""Whether a completion has what its text says, judged with the offline describer's vocabulary.

The texts of the data come from :mod:`csgpt.annotate.describe`, so a text is read back into
the features it names ("2 pins with a through hole each on top": two pieces called pin, each
with one through hole, on top) by the words that module writes: its nouns, hole kinds,
diameters, placements and "N more pieces". The completion is described by the same module, and
each fact the text names is looked up among the completion's features:

- for each feature named, that the completion has a feature with its noun, the same count of
  pieces, each of its details (holes, diameters, cutouts) and its placement;
- that the completion has as many pieces in all as the text counts (shown and "more").

The score is the share of facts found. A free-form text (a vision-language model's) is read as
far as it uses these words; a text with none of them has no score.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from csgpt.annotate.describe import Feature, describe_cells
from csgpt.csg.cells import Cell
from csgpt.errors import CsgptError, ScriptError, UnsupportedSurfaceError
from csgpt.script.reader import read_completion, read_script

__all__ = ["Named", "TextFacts", "named_features", "read_text", "text_following", "text_following_cells"]

NOUNS = (
    "plate",
    "upright plate",
    "bar",
    "post",
    "cube",
    "block",
    "ring",
    "tube",
    "hollow boss",
    "pin",
    "cylindrical boss",
    "disc",
    "rod",
    "cylinder",
    "stepped shaft",
    "stepped boss",
    "stepped disc",
    "hollow stepped shaft",
    "hollow stepped boss",
    "hollow stepped disc",
    "half cylinder",
    "quarter cylinder",
    "rounded block",
    "curved piece",
    "wedge",
)
"""Every noun :mod:`csgpt.annotate.describe` names a piece with."""

HOLES = ("through hole", "blind hole", "curved cutout", "hole", "chamfer", "sloped face")
"""The hole kinds it names (longest first, so ``hole`` matches last), and the tilted cuts of a box."""

PLACEMENTS = ("on top", "underneath", "on the side", "in a round cutout", "around a cylinder")
"""The placements it names."""

NUMBER_WORDS = {"a": 1, "an": 1, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6}
"""Counts a free-form text may spell out (the describer writes digits, and "a" for one)."""


def _alternatives(words: Sequence[str]) -> str:
    return "|".join(re.escape(w) for w in sorted(words, key=len, reverse=True))


_NUMBER = rf"\d+|{_alternatives(list(NUMBER_WORDS))}"
_PLACE = _alternatives(PLACEMENTS)
_TOKEN = re.compile(
    rf"\((?P<having>{_NUMBER}) with\b"
    rf"|\b(?:all (?P<all>{_PLACE})"
    rf"|(?P<place>{_PLACE})"
    rf"|(?P<more>{_NUMBER}) more pieces?"
    rf"|(?P<diameters>{_NUMBER}) diameters"
    rf"|(?P<hole_count>{_NUMBER}) (?P<hole>{_alternatives(HOLES)})s?"
    rf"|(?P<cutouts>cutouts)"
    rf"|(?:(?P<count>{_NUMBER}) )?(?P<noun>{_alternatives(NOUNS)})(?:es|s)?)\b"
)
"""One word group of a text: a feature's noun (with its count), a detail, a placement, and so on."""


def _number(word: str) -> int:
    return int(word) if word.isdigit() else NUMBER_WORDS[word]


@dataclass
class Named:
    """One feature as a text names it.

    Attributes:
        count: how many pieces.
        noun: what each is.
        details: what they have, each as ``<count> <kind>`` (``1 through hole``, ``3 diameters``) or ``cutouts``.
        placement: where they sit, or empty.
        having: how many of them have the details, when the text says not all do.
    """

    count: int
    noun: str
    details: list[str]
    placement: str = ""
    having: int | None = None


@dataclass(frozen=True)
class TextFacts:
    """What a text names: its features, and how many more pieces it counts without naming them."""

    features: tuple[Named, ...]
    more: int = 0

    @property
    def pieces(self) -> int:
        return sum(f.count for f in self.features) + self.more


def _detail(m: re.Match[str]) -> str | None:
    if m["diameters"]:
        return f"{_number(m['diameters'])} diameters"
    if m["hole"]:
        count = _number(m["hole_count"])
        return f"{count} {m['hole']}" + ("s" if count != 1 else "")
    return "cutouts" if m["cutouts"] else None


def read_text(text: str) -> TextFacts:
    """The features a text names, read with the describer's vocabulary (anything else is skipped)."""
    features: list[Named] = []
    more = 0
    common = ""
    for m in _TOKEN.finditer(text.lower()):
        if m["noun"]:
            features.append(Named(_number(m["count"]) if m["count"] else 1, m["noun"], []))
        elif m["all"]:
            common = m["all"]
        elif m["more"]:
            more += _number(m["more"])
        elif features and m["place"]:
            features[-1].placement = m["place"]
        elif features and m["having"]:
            features[-1].having = _number(m["having"])
        elif features and (detail := _detail(m)):
            features[-1].details.append(detail)
    for f in features:
        f.placement = f.placement or common
    return TextFacts(tuple(features), more)


def named_features(features: Sequence[Feature]) -> TextFacts:
    """The describer's features in the form :func:`read_text` reads a text into."""
    named = []
    for f in features:
        details = [d for text in f.details for m in _TOKEN.finditer(text) if (d := _detail(m))]
        named.append(Named(f.count, f.noun, details, f.placement, f.having))
    return TextFacts(tuple(named))


def _facts_of(wanted: Named, found: Named | None) -> list[tuple[str, bool]]:
    """Each fact of one named feature, and whether the completion's feature ``found`` has it."""
    facts = [
        (wanted.noun, found is not None),
        (f"{wanted.count} x {wanted.noun}", found is not None and found.count == wanted.count),
    ]
    for d in wanted.details:
        label = f"{wanted.noun}: {d}" + (f" ({wanted.having} of them)" if wanted.having is not None else "")
        has = found is not None and d in found.details and found.having == wanted.having
        facts.append((label, has))
    if wanted.placement:
        facts.append((f"{wanted.noun}: {wanted.placement}", found is not None and found.placement == wanted.placement))
    return facts


def _match(wanted: TextFacts, found: TextFacts) -> list[tuple[str, bool]]:
    """The facts of ``wanted``, each feature matched to the unused feature of ``found`` that has most of them."""
    unused = list(found.features)
    facts: list[tuple[str, bool]] = []
    for w in wanted.features:
        candidates = [f for f in unused if f.noun == w.noun]
        best = max(candidates, key=lambda f: sum(ok for _, ok in _facts_of(w, f)), default=None)
        if best is not None:
            unused.remove(best)
        facts += _facts_of(w, best)
    facts.append((f"{wanted.pieces} piece{'s' if wanted.pieces != 1 else ''} in all", found.pieces == wanted.pieces))
    return facts


def _result(
    score: float | None, facts: list[tuple[str, bool]], described: str | None, error: str | None
) -> dict[str, Any]:
    return {
        "score": score,
        "facts": len(facts),
        "matched": [label for label, ok in facts if ok],
        "missing": [label for label, ok in facts if not ok],
        "described": described,
        "error": error,
    }


def text_following_cells(
    input_cells: Sequence[Cell], generated_cells: Sequence[Cell] | None, text: str, *, error: str = "no completion"
) -> dict[str, Any]:
    """:func:`text_following` for cells already read; ``generated_cells=None`` when the completion did not read.

    Args:
        input_cells: the input's cells.
        generated_cells: the completion's cells, or ``None``.
        text: what the completion should be.
        error: why there are no completion cells (reported when ``generated_cells`` is ``None``).

    Returns:
        As :func:`text_following`.
    """
    wanted = read_text(text)
    if not wanted.features:
        return _result(None, [], None, f"the text names nothing the describer's words cover: {text!r}")
    nothing = [(label, False) for label, _ in _match(wanted, TextFacts(()))]
    if generated_cells is None:
        return _result(0.0, nothing, None, error)
    try:
        note = describe_cells(input_cells, generated_cells)
    except UnsupportedSurfaceError as e:
        return _result(None, [], None, f"the describer cannot read the completion: {e}")
    except CsgptError as e:  # an unbounded or empty completion has none of what a text names
        return _result(0.0, nothing, None, f"the describer cannot read the completion: {e}")
    facts = _match(wanted, named_features(note.features))
    return _result(sum(ok for _, ok in facts) / len(facts), facts, note.text, None)


def text_following(input_script: str, generated: str | None, text: str) -> dict[str, Any]:
    """How much of what ``text`` says the completion ``generated`` of ``input_script`` has.

    Returns:
        ``score``: the share of the text's facts the completion has (0 when the completion does
        not read or cannot be described; ``None`` when the text names nothing the describer's
        words cover, or the completion has surfaces the describer does not handle); ``facts``:
        how many facts; ``matched`` and ``missing``: the facts, as short labels; ``described``:
        the describer's note on the completion; ``error``: why the score is 0 or ``None``, else ``None``.

    Raises:
        ScriptError: the input script does not read (the completion's errors are reported, not raised).
    """
    context = read_script(input_script, "<input>")
    if generated is None:
        return text_following_cells(context.cells, None, text)
    try:
        completion = read_completion(generated, context)
    except ScriptError as e:
        return text_following_cells(context.cells, None, text, error=str(e))
    return text_following_cells(context.cells, completion.cells, text)
