"""The describer's note in other words: phrasings to train on, and held-out ones to measure with.

The describer writes one canonical note per pair ("cylindrical boss on top"). A model trained on
that alone follows those exact phrases, so the note is also written in other words, from the
note's features rather than its text, so that the meaning stays exactly the same: the same
pieces, counts, holes and placements, only other words and order.

Every slot of a phrasing is drawn from a table with a random generator seeded per row
(:func:`row_seed`): the word for each noun, detail and placement, an article before a single
piece, the word "with", the order of the listed features, and a sentence around the note. Over
a corpus every choice is seen.

- :data:`TRAINING` (``phrasings="train"``): synonyms ("round boss"), an optional article, "on
  the top face" for "on top", the features listed in either order, "add ...".
- :data:`HELDOUT` (``phrasings="heldout"``): words the training tables never use ("circular
  stud", "on the upper face"), counts spelt out ("two dowels"), the placement before the piece
  ("on the upper face, a circular stud") and a sentence around the note ("Please add ... to this
  part."). Only evaluation uses them, so text following can be measured on phrasings the model
  never saw; it is judged against the canonical note's facts, whatever the prompt said.
"""

from __future__ import annotations

import hashlib
import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

from csgpt.annotate.describe import MAX_FEATURES, Feature, Note
from csgpt.errors import CsgptError

__all__ = ["HELDOUT", "PHRASINGS", "TRAINING", "Phrasing", "Phrasings", "phrase", "row_seed"]

Phrasings = Literal["describer", "train", "heldout"]
"""Which words a note is written in: the describer's own, a training phrasing, or a held-out one."""

PHRASINGS: tuple[Phrasings, ...] = ("describer", "train", "heldout")


@dataclass(frozen=True)
class Phrasing:
    """The choices for each slot of a note written in other words.

    Attributes:
        nouns: for each noun the describer names, the words that may stand for it.
        details: for each hole kind or cut (and ``diameter``, ``cutout``), its words, singular.
        placements: for each placement the describer names, the words that may stand for it.
        articles: what comes before a single piece ("" for nothing, ``a``: "a" or "an").
        spelt: whether counts up to nine are spelt out ("two").
        withs: the word before a piece's details.
        each: the word after the details of several pieces ("with a hole each").
        having: how "(1 with a hole)" is written, ``{n}`` the count and ``{details}`` the details.
        placed_first: whether the placement may come before the piece, when the note names one
            feature only ("on the upper face, a boss").
        all_placed: how a placement common to all listed features is written, ``{list}`` and ``{place}``.
        more: how the pieces not named are counted, ``{n}`` the count, ``{pieces}`` "piece(s)".
        pieces: the word for a piece not named, singular.
        joins: the word before the last listed feature.
        frames: the sentence around the whole note, ``{note}`` the note.
    """

    nouns: Mapping[str, tuple[str, ...]]
    details: Mapping[str, tuple[str, ...]]
    placements: Mapping[str, tuple[str, ...]]
    articles: tuple[str, ...]
    spelt: bool
    withs: tuple[str, ...]
    each: tuple[str, ...]
    having: tuple[str, ...]
    placed_first: tuple[bool, ...]
    all_placed: tuple[str, ...]
    more: tuple[str, ...]
    pieces: tuple[str, ...]
    joins: tuple[str, ...]
    frames: tuple[str, ...]


TRAINING = Phrasing(
    nouns={
        "plate": ("plate", "flat plate"),
        "upright plate": ("upright plate", "vertical plate"),
        "bar": ("bar", "beam"),
        "post": ("post", "pillar"),
        "cube": ("cube", "cubic block"),
        "block": ("block", "box"),
        "ring": ("ring", "washer"),
        "tube": ("tube", "pipe"),
        "hollow boss": ("hollow boss", "bored boss"),
        "pin": ("pin", "peg"),
        "cylindrical boss": ("cylindrical boss", "round boss"),
        "disc": ("disc", "disk"),
        "rod": ("rod", "round bar"),
        "cylinder": ("cylinder", "cylindrical piece"),
        "stepped shaft": ("stepped shaft", "shouldered shaft"),
        "stepped boss": ("stepped boss", "shouldered boss"),
        "stepped disc": ("stepped disc", "shouldered disc"),
        "hollow stepped shaft": ("hollow stepped shaft", "bored stepped shaft"),
        "hollow stepped boss": ("hollow stepped boss", "bored stepped boss"),
        "hollow stepped disc": ("hollow stepped disc", "bored stepped disc"),
        "half cylinder": ("half cylinder", "half round"),
        "quarter cylinder": ("quarter cylinder", "quarter round"),
        "rounded block": ("rounded block", "round-edged block"),
        "curved piece": ("curved piece", "curved part"),
        "wedge": ("wedge", "ramp"),
    },
    details={
        "through hole": ("through hole", "through-hole"),
        "blind hole": ("blind hole", "dead-end hole"),
        "hole": ("hole",),
        "curved cutout": ("curved cutout", "curved notch"),
        "chamfer": ("chamfer", "bevel"),
        "sloped face": ("sloped face", "slanted face"),
        "diameter": ("diameter", "different diameter"),
        "cutout": ("cutout", "cut-out"),
    },
    placements={
        "on top": ("on top", "on the top face"),
        "underneath": ("underneath", "on the bottom face", "below"),
        "on the side": ("on the side", "on a side face"),
        "in a round cutout": ("in a round cutout", "in a circular cutout"),
        "around a cylinder": ("around a cylinder", "around a round piece"),
    },
    articles=("", "a"),
    spelt=False,
    withs=("with", "having"),
    each=("each",),
    having=("({n} with {details})", "({n} of them with {details})"),
    placed_first=(False,),
    all_placed=("{list}, all {place}", "{list}, all of them {place}"),
    more=("{n} more {pieces}", "{n} other {pieces}"),
    pieces=("piece",),
    joins=("and",),
    frames=("{note}", "add {note}"),
)
"""The phrasings a model is trained on (``csgpt annotate --phrasings train``)."""

HELDOUT = Phrasing(
    nouns={
        "plate": ("slab", "sheet"),
        "upright plate": ("standing slab", "wall"),
        "bar": ("rail", "strip"),
        "post": ("column", "upright bar"),
        "cube": ("cubic brick", "square brick"),
        "block": ("brick", "chunk"),
        "ring": ("annular disk", "collar"),
        "tube": ("sleeve", "hollow cylinder"),
        "hollow boss": ("hollow stud", "bushing"),
        "pin": ("dowel", "stud pin"),
        "cylindrical boss": ("circular stud", "round stud"),
        "disc": ("round slab", "puck"),
        "rod": ("spindle", "long cylinder"),
        "cylinder": ("drum", "round billet"),
        "stepped shaft": ("tiered shaft", "multi-step shaft"),
        "stepped boss": ("tiered stud", "multi-step stud"),
        "stepped disc": ("tiered puck", "multi-step puck"),
        "hollow stepped shaft": ("hollow tiered shaft", "tiered sleeve"),
        "hollow stepped boss": ("hollow tiered stud", "tiered bushing"),
        "hollow stepped disc": ("hollow tiered puck", "tiered collar"),
        "half cylinder": ("semicylinder", "half drum"),
        "quarter cylinder": ("quadrant", "quarter drum"),
        "rounded block": ("filleted brick", "curved-edge brick"),
        "curved piece": ("bent shape", "curvy shape"),
        "wedge": ("tapered brick", "inclined brick"),
    },
    details={
        "through hole": ("clearance hole", "full-depth hole"),
        "blind hole": ("pocket hole", "closed-bottom hole"),
        "hole": ("opening", "bore"),
        "curved cutout": ("curved recess", "rounded notch"),
        "chamfer": ("beveled edge", "angled edge"),
        "sloped face": ("inclined face", "tilted face"),
        "diameter": ("diameter step", "distinct diameter"),
        "cutout": ("recess", "pocket"),
    },
    placements={
        "on top": ("on the upper face", "above it"),
        "underneath": ("on the underside", "beneath"),
        "on the side": ("at the side", "on one flank"),
        "in a round cutout": ("inside a round recess", "set into a circular opening"),
        "around a cylinder": ("wrapped round a cylinder", "encircling a cylinder"),
    },
    articles=("one", "a single"),
    spelt=True,
    withs=("featuring", "that has"),
    each=("apiece",),
    having=("({n} of those featuring {details})", "({n} among them featuring {details})"),
    placed_first=(True, False),
    all_placed=("{place}: {list}", "{list}, every one {place}"),
    more=("{n} further {pieces}", "{n} additional {pieces}"),
    pieces=("part", "bit"),
    joins=("along with", "plus"),
    frames=(
        "Please add {note} to this part.",
        "This part still needs {note}.",
        "Could you model {note} here?",
        "I'd like {note} next.",
    ),
)
"""The phrasings kept for evaluation only (``csgpt evaluate --text-phrasing heldout``)."""

_TABLES = {"train": TRAINING, "heldout": HELDOUT}

_DETAILS = ("through hole", "blind hole", "curved cutout", "hole", "chamfer", "sloped face", "diameter", "cutout")
"""The kinds a describer's detail names (``a through hole``, ``3 diameters``, ``cutouts``), longest first."""

_NUMBERS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine")


def row_seed(row: Mapping[str, Any]) -> int:
    """The seed of a row's phrasing: a hash of its input and output scripts, the same on every run."""
    key = f"{row.get('input', '')}\x00{row.get('output', '')}".encode()
    return int.from_bytes(hashlib.sha256(key).digest()[:8], "big")


def _plural(words: str) -> str:
    return words + ("es" if words.endswith(("s", "x", "ch", "sh")) else "s")


def _detail(detail: str) -> tuple[int | None, str]:
    """A describer's detail as its count (``None``: "cutouts", no count) and kind."""
    if detail == "cutouts":
        return None, "cutout"
    count, _, rest = detail.partition(" ")
    for kind in _DETAILS:
        if rest in (kind, _plural(kind)):
            return (1 if count in ("a", "an") else int(count)), kind
    raise CsgptError(f"a detail the phrasings do not know: {detail!r}; add its kind to csgpt.annotate.phrasings")


class _Writer:
    """One row's choices: each slot drawn once, so a noun keeps its word all through the note."""

    def __init__(self, table: Phrasing, seed: int) -> None:
        self.table = table
        self.rng = random.Random(seed)
        self.chosen: dict[tuple[str, str], str] = {}

    def pick(self, slot: str, key: str, choices: Sequence[Any]) -> Any:
        if (slot, key) not in self.chosen:
            self.chosen[slot, key] = self.rng.choice(list(choices))
        return self.chosen[slot, key]

    def count(self, n: int, words: str) -> str:
        """``n`` of ``words``: "two dowels", "2 pins", a single one with the row's article."""
        if n != 1:
            number = _NUMBERS[n] if self.table.spelt and n < len(_NUMBERS) else str(n)
            return f"{number} {_plural(words)}"
        article = self.pick("article", "", self.table.articles)
        if article == "a" and words[0] in "aeiou":
            article = "an"
        return f"{article} {words}".strip()

    def detail(self, detail: str) -> str:
        n, kind = _detail(detail)
        words = self.pick("detail", kind, self.table.details[kind])
        if n is None:
            return _plural(words)
        if n == 1:
            article = "an" if words[0] in "aeiou" else "a"
            return f"{_NUMBERS[1] if self.table.spelt else article} {words}"
        return f"{_NUMBERS[n] if self.table.spelt and n < len(_NUMBERS) else n} {_plural(words)}"

    def place(self, placement: str) -> str:
        return str(self.pick("place", placement, self.table.placements[placement]))

    def feature(self, f: Feature, with_placement: bool, alone: bool) -> str:
        try:
            noun = self.pick("noun", f.noun, self.table.nouns[f.noun])
        except KeyError:
            raise CsgptError(
                f"a noun the phrasings do not know: {f.noun!r}; add it to csgpt.annotate.phrasings"
            ) from None
        words = self.count(f.count, noun)
        if f.details:
            details = [self.detail(d) for d in f.details]
            joined = " and ".join(details)
            if f.having is not None:
                number = _NUMBERS[f.having] if self.table.spelt and f.having < len(_NUMBERS) else str(f.having)
                words += " " + self.pick("having", "", self.table.having).format(n=number, details=joined)
            else:
                with_ = self.pick("with", "", self.table.withs)
                if f.count > 1 and with_.endswith(" has"):  # "two slabs that have a hole each"
                    with_ = with_.removesuffix("has") + "have"
                words += f" {with_} {joined}" + (f" {self.pick('each', '', self.table.each)}" if f.count > 1 else "")
        if not (with_placement and f.placement):
            return words
        place = self.place(f.placement)
        if alone and self.pick("placed_first", "", self.table.placed_first):
            return f"{place}, {words}"
        return f"{words} {place}"

    def join(self, phrases: Sequence[str]) -> str:
        if len(phrases) == 1:
            return phrases[0]
        return ", ".join(phrases[:-1]) + f" {self.pick('join', '', self.table.joins)} " + phrases[-1]


def phrase(note: Note, phrasings: Phrasings, seed: int) -> str:
    """The note in the words of ``phrasings``, the choices drawn with ``seed``.

    Args:
        note: the describer's note (:func:`csgpt.annotate.describe.describe_cells`).
        phrasings: ``describer`` (the note's own text), ``train`` or ``heldout``.
        seed: the row's seed (:func:`row_seed`).

    Returns:
        One line that says what the note says: the same pieces, counts, holes and placements.

    Raises:
        CsgptError: unknown phrasings, or a noun or detail the tables lack.
    """
    if phrasings == "describer":
        return note.text
    if phrasings not in _TABLES:
        raise CsgptError(f"phrasings must be one of {', '.join(PHRASINGS)}, not {phrasings!r}")
    w = _Writer(_TABLES[phrasings], seed)
    shown, rest = list(note.features[:MAX_FEATURES]), note.features[MAX_FEATURES:]
    if w.pick("order", "", (False, True)):
        shown.reverse()
    places = {f.placement for f in shown}
    common = len(shown) > 1 and len(places) == 1 and "" not in places
    alone = len(shown) == 1 and not rest
    phrases = [w.feature(f, with_placement=not common, alone=alone) for f in shown]
    if rest:
        more = sum(f.count for f in rest)
        pieces = w.pick("pieces", "", w.table.pieces)
        number = _NUMBERS[more] if w.table.spelt and more < len(_NUMBERS) else str(more)
        phrases.append(
            w.pick("more", "", w.table.more).format(n=number, pieces=pieces if more == 1 else _plural(pieces))
        )
    text = w.join(phrases)
    if common:
        text = w.pick("all", "", w.table.all_placed).format(list=text, place=w.place(shown[0].placement))
    return str(w.pick("frame", "", w.table.frames).format(note=text))
