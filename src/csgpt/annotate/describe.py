"""The offline annotator: a very short, informal note on the output of a pair, read off its cells.

The note names what the output is made of ("plate with 2 through holes", "4 pins on top",
"stepped shaft, 3 diameters"), and every word of it is decided by exact geometry, never guessed
(:mod:`csgpt.annotate.pieces` reads the output into pieces, their holes and contacts):

- *Nouns.* A box is a plate, upright plate, bar, post, cube or block by its proportions
  (:data:`THIN`, :data:`LONG`, :data:`CUBE`); a whole cylinder is a disc, cylinder or rod by
  length over diameter (:data:`DISC`, :data:`ROD`), a ring or tube with a bore, and a boss or pin
  when it stands on its end face; a cylinder its planes cut is a half or quarter cylinder by its
  volume, or else a rounded block. A stepped piece is a stepped shaft when at least as long as
  its largest diameter, else a stepped boss on its end face or a stepped disc, with its count of
  diameters ("stepped shaft, 3 diameters").
- *Tilted planes.* A piece of planes that its tilted planes cut to half its box or less is a
  wedge; a box cut less has its chamfers and sloped faces as details ("plate with a through
  hole and 3 chamfers"). Cylinders that tilted planes cut are named as if the planes were not
  there.
- *Placement.* "on top" or "underneath" when the piece rests across a z plane on what it is
  attached to (from above or from below, not both); else "on the side" (across an x or y plane),
  "in a round cutout" or "around a cylinder", when it touches in that one way only.

Pieces alike in noun, details and placement are counted together; the note lists the largest
:data:`MAX_FEATURES` groups by volume and counts the rest, unless there are more groups than
that and the output fills most of its bounding box (:data:`SUMMARY_FILL`): then it is that box,
named by its proportions, "with cutouts" and its holes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from csgpt.annotate.pieces import SAME, Piece, contacts, read_pieces, solid_halfspaces
from csgpt.csg.cells import Cell
from csgpt.csg.volume import cell_volume

__all__ = [
    "CUBE",
    "DISC",
    "LONG",
    "MAX_FEATURES",
    "ROD",
    "SUMMARY_FILL",
    "THIN",
    "Feature",
    "Note",
    "describe",
    "describe_cells",
]

THIN = 0.5
"""A box is a plate when its smallest side is at most this share of its middle side."""

LONG = 0.4
"""A box is a bar (a post when upright) when its middle side is at most this share of its longest."""

CUBE = 1.15
"""A box is a cube when its longest side is at most this many times its shortest."""

DISC = 0.5
"""A cylinder is a disc when its length is at most this many times its diameter."""

ROD = 3.0
"""A cylinder is a rod when its length is at least this many times its diameter."""

MAX_FEATURES = 3
"""Most groups of pieces a note names; the rest are counted as "more pieces"."""

SUMMARY_FILL = 0.6
"""An output of more groups than :data:`MAX_FEATURES` that fills at least this share of its
bounding box is told as that box "with cutouts" (and its holes) instead."""


@dataclass(frozen=True)
class Feature:
    """A group of alike pieces, as the note names it.

    Attributes:
        count: how many pieces.
        noun: what each is (``plate``, ``cylindrical boss``, ``stepped shaft``, ...).
        details: what the pieces have (``2 through holes``), or what the whole is (``3 diameters``).
        placement: where they sit (``on top``, ``underneath``, ``on the side``, ...) or empty.
        volume: their total volume (mm^3).
        having: how many of the pieces have the details, when not all do.
    """

    count: int
    noun: str
    details: tuple[str, ...]
    placement: str
    volume: float
    having: int | None = None

    def phrase(self, with_placement: bool = True) -> str:
        words = self.noun if self.count == 1 else f"{self.count} {_plural(self.noun)}"
        details = list(self.details)
        listed = bool(details) and details[0].endswith(" diameters")
        if listed:  # "stepped shaft, 3 diameters, 4 through holes"
            words += ", " + ", ".join(details)
            details = []
        if details:
            joined = " and ".join(details)
            if self.having is not None:
                words += f" ({self.having} with {joined})"
            else:
                words += f" with {joined}" + (" each" if self.count > 1 else "")
        if with_placement and self.placement:
            words += (", " if listed else " ") + self.placement
        return words


@dataclass(frozen=True)
class Note:
    """The note on an output: its text and the features it was made from."""

    text: str
    features: tuple[Feature, ...]
    pieces: tuple[Piece, ...]


def _plural(noun: str) -> str:
    return noun + ("es" if noun.endswith("s") else "s")


def _a(count: int, thing: str) -> str:
    return f"a {thing}" if count == 1 else f"{count} {_plural(thing)}"


_PLACEMENT = {
    "top": "on top",
    "bottom": "underneath",
    "side": "on the side",
    "in": "in a round cutout",
    "around": "around a cylinder",
}


def _placement(touches: set[str]) -> str:
    """The placement word: resting on something (from above or below) first, else the one way it touches."""
    if ("top" in touches) != ("bottom" in touches):
        return _PLACEMENT["top" if "top" in touches else "bottom"]
    where = touches - {"end", "top", "bottom"}
    return _PLACEMENT[next(iter(where))] if len(where) == 1 and not touches & {"top", "bottom"} else ""


def _box_noun(piece: Piece) -> str:
    """Plate, upright plate, bar, post, cube or block, by the proportions of the piece's box."""
    sides = sorted(range(3), key=piece.size)
    short, middle, long = (piece.size(k) for k in sides)
    if short <= THIN * middle:
        return "plate" if sides[0] == 2 else "upright plate"
    if middle <= LONG * long:
        return "post" if sides[2] == 2 else "bar"
    return "cube" if long <= CUBE * short else "block"


def _hole_details(kinds: Sequence[str]) -> list[str]:
    details = []
    for kind, name in (
        ("through", "through hole"),
        ("blind", "blind hole"),
        ("hole", "hole"),
        ("cutout", "curved cutout"),
    ):
        if kinds.count(kind):
            details.append(_a(kinds.count(kind), name))
    return details


def _noun(piece: Piece) -> tuple[str, list[str]]:
    """What the piece is, and the details it has (its holes)."""
    holes = list(piece.holes.values())
    bored = "bore" in holes
    details = _hole_details(holes)
    if piece.shape == "box":
        for cut in ("chamfer", "sloped face"):
            if piece.cuts.count(cut):
                details.append(_a(piece.cuts.count(cut), cut))
        return _box_noun(piece), details
    if piece.shape == "wedge":
        return "wedge", details
    if piece.shape == "cylinder":
        assert piece.circle is not None
        length, diameter = piece.size(piece.circle.axis), 2.0 * piece.circle.r
        standing = "end" in piece.touches
        short, long = length <= DISC * diameter, length >= ROD * diameter
        if bored:
            noun = "ring" if short else "tube" if long or not standing else "hollow boss"
        elif standing:
            noun = "pin" if long else "cylindrical boss"
        else:
            noun = "disc" if short else "rod" if long else "cylinder"
        return noun, details
    if piece.shape == "stepped":
        assert piece.circle is not None
        if piece.size(piece.circle.axis) >= 2.0 * max(piece.radii):
            noun = "stepped shaft"
        else:
            noun = "stepped boss" if "end" in piece.touches else "stepped disc"
        details.insert(0, f"{len(piece.radii)} diameters")
        return ("hollow " if bored else "") + noun, details
    if piece.shape == "partial":
        assert piece.circle is not None
        c = piece.circle
        whole = math.pi * c.r * c.r * piece.size(c.axis)
        solid = cell_volume(Cell(tuple(solid_halfspaces(piece))))
        for share, noun in ((0.5, "half cylinder"), (0.25, "quarter cylinder")):
            if abs(solid / whole - share) <= 1e-3:
                return noun, details
        return "rounded block", details
    return "curved piece", details


def describe_cells(input_cells: Sequence[Cell], output_cells: Sequence[Cell]) -> Note:
    """The note on ``output_cells``, placed against ``input_cells`` (which may be empty).

    Raises:
        CsgptError: the output has no cell of positive volume.
        GeometryError: an output cell is unbounded.
        UnsupportedSurfaceError: a cell has a general (tilted) cylinder.
    """
    pieces = read_pieces(input_cells, output_cells)
    features = _features(pieces)
    if len(features) > MAX_FEATURES:
        features = _summary(pieces, input_cells, output_cells) or features
    return Note(_text(features), tuple(features), tuple(pieces))


def _summary(
    pieces: Sequence[Piece], input_cells: Sequence[Cell], output_cells: Sequence[Cell]
) -> list[Feature] | None:
    """An output of many kinds of pieces that fills most of its box, told as that box with cutouts.

    ``None`` when it fills less than :data:`SUMMARY_FILL` of its box (listing the pieces is better).
    """
    lo = [min(p.lo[k] for p in pieces) for k in range(3)]
    hi = [max(p.hi[k] for p in pieces) for k in range(3)]
    volume = sum(p.volume for p in pieces)
    whole = Piece([], "box", lo, hi, volume=volume)
    box = math.prod(whole.size(k) for k in range(3))
    if volume < SUMMARY_FILL * box:
        return None
    kinds = [kind for p in pieces for kind in p.holes.values() if kind != "cutout"]
    details = (["cutouts"] if volume < (1.0 - SAME) * box else []) + _hole_details(kinds)
    touches = {t for cell in output_cells for other in input_cells for t in contacts(cell, other, None)}
    return [Feature(1, _box_noun(whole), tuple(details), _placement(touches), volume)]


def _features(pieces: Sequence[Piece]) -> list[Feature]:
    """Pieces alike in noun, details and placement counted together; a group with no details and
    one with some, of the same noun and placement, told as one ("2 plates (1 with a hole)")."""
    groups: dict[tuple[str, tuple[str, ...], str], list[Piece]] = {}
    for piece in pieces:
        noun, details = _noun(piece)
        groups.setdefault((noun, tuple(details), _placement(piece.touches)), []).append(piece)
    features = [
        Feature(len(group), noun, details, placement, sum(p.volume for p in group))
        for (noun, details, placement), group in groups.items()
    ]
    for f in list(features):
        alike = [g for g in features if (g.noun, g.placement) == (f.noun, f.placement)]
        if len(alike) == 2 and f in features and sum(not g.details for g in alike) == 1:
            plain, detailed = sorted(alike, key=lambda g: len(g.details))
            features.remove(plain)
            features[features.index(detailed)] = Feature(
                plain.count + detailed.count,
                f.noun,
                detailed.details,
                f.placement,
                plain.volume + detailed.volume,
                detailed.count,
            )
    return sorted(features, key=lambda f: -f.volume)


def _text(features: list[Feature]) -> str:
    shown, rest = features[:MAX_FEATURES], features[MAX_FEATURES:]
    places = {f.placement for f in shown}
    common = len(shown) > 1 and len(places) == 1 and "" not in places
    phrases = [f.phrase(with_placement=not common) for f in shown]
    if rest:
        more = sum(f.count for f in rest)
        phrases.append(f"{more} more piece" + ("s" if more > 1 else ""))
    text = phrases[0] if len(phrases) == 1 else ", ".join(phrases[:-1]) + " and " + phrases[-1]
    return text + (f", all {shown[0].placement}" if common else "")


def describe(input_cells: Sequence[Cell], output_cells: Sequence[Cell]) -> str:
    """The note's text: see :func:`describe_cells`.

    Raises:
        CsgptError: the output has no cell of positive volume.
        GeometryError: an output cell is unbounded.
        UnsupportedSurfaceError: a cell has a general (tilted) cylinder.
    """
    return describe_cells(input_cells, output_cells).text
