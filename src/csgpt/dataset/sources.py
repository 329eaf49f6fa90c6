"""The sources of a dataset: named folders of converted parts, each with its kind, weight and licence.

One dataset may combine synthetic parts with real ones (MFCAD, ABC, KiCad). A source is written
``NAME=DIR`` on the command line; the known names below bring their licence and kind, any other
name needs its licence given (``--licence NAME=TEXT``). A plain ``DIR`` is a source named
:data:`UNNAMED` whose licence is not stated, as a dataset of one folder always was.

A source's weight scales its share of the train pairs: each train pair of the source is written
``floor(weight)`` times, and once more with probability ``weight - floor(weight)`` (drawn from the
seed and the pair, so the choice of a pair does not move when other parts are added). Test pairs
are never weighted: they measure, they do not teach.
"""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from csgpt.convert.sources import REAL_SOURCES
from csgpt.errors import CsgptError

__all__ = ["KNOWN_SOURCES", "UNNAMED", "Kind", "Source", "copies", "parse_sources"]

Kind = Literal["synthetic", "real", "unknown"]

UNNAMED = "parts"
"""The name of a source given as a plain folder."""

NAME = re.compile(r"[a-z][a-z0-9_-]{0,31}")
RESERVED = ("real", "all", "unknown")
"""Names of the evaluation report's groups of sources, so no source may take them."""


@dataclass(frozen=True)
class KnownSource:
    kind: Kind
    licence: str


KNOWN_SOURCES: dict[str, KnownSource] = {
    "synthetic": KnownSource("synthetic", "csgpt's own parametric parts (`csgpt synth`), under csgpt's licence"),
    "mfcad": KnownSource("real", REAL_SOURCES["mfcad"].licence),
    "abc": KnownSource("real", REAL_SOURCES["abc-large"].licence),
    "kicad": KnownSource("real", REAL_SOURCES["kicad"].licence),
}
"""Sources whose kind and licence are known by name (a real one's licence is its converted source's)."""


@dataclass(frozen=True)
class Source:
    """One folder of converted parts in a dataset.

    Attributes:
        name: the source's name (lower case letters, digits, ``_`` and ``-``); the rows' ``source``.
        path: the ``csgpt convert`` folder.
        weight: how many times each train pair is written, on average (0 leaves the source out of train).
        licence: the terms the parts come under, or None when not stated.
        kind: synthetic, real, or unknown.
    """

    name: str
    path: Path
    weight: float = 1.0
    licence: str | None = None
    kind: Kind = "unknown"

    def record(self) -> dict[str, object]:
        """The source as ``dataset.json`` and a model card record it."""
        return {"name": self.name, "path": str(self.path), "weight": self.weight, "licence": self.licence,
                "kind": self.kind}  # fmt: skip


def _pairs(specs: list[str], what: str, problems: list[str]) -> dict[str, str]:
    found = {}
    for spec in specs:
        name, sep, value = spec.partition("=")
        if not sep or not name or not value:
            problems.append(f"{what} {spec!r}: write NAME=VALUE")
            continue
        found[name] = value
    return found


def parse_sources(
    specs: list[str | Path], weights: list[str] | None = None, licences: list[str] | None = None
) -> list[Source]:
    """The sources named on a command line, in the order given.

    Args:
        specs: ``NAME=DIR`` or a plain ``DIR`` (named :data:`UNNAMED`; at most one of those).
        weights: ``NAME=WEIGHT`` for any source (default 1).
        licences: ``NAME=TEXT``, needed for a source whose name is not in :data:`KNOWN_SOURCES`.

    Raises:
        CsgptError: every problem at once: a bad name, a name given twice, a weight that is not a
            number of at least 0, a weight or licence for no source, a named source of unknown licence.
    """
    problems: list[str] = []
    weight_of = _pairs(weights or [], "--weight", problems)
    licence_of = _pairs(licences or [], "--licence", problems)
    sources: list[Source] = []
    for spec in specs:
        text = str(spec)
        name, sep, folder = text.partition("=")
        if not sep or "/" in name or not name:
            name, folder = UNNAMED, text
        if not NAME.fullmatch(name):
            problems.append(f"source name {name!r}: use lower case letters, digits, '_' and '-' (at most 32)")
            continue
        if name in RESERVED:
            problems.append(f"source name {name!r} is reserved for the report's groups ({', '.join(RESERVED)})")
            continue
        if any(s.name == name for s in sources):
            problems.append(f"source {name!r} is given twice")
            continue
        weight = 1.0
        if name in weight_of:
            try:
                weight = float(weight_of[name])
            except ValueError:
                weight = math.nan
            if not (math.isfinite(weight) and weight >= 0):
                problems.append(f"--weight {name}={weight_of[name]}: a weight is a number of at least 0")
        known = KNOWN_SOURCES.get(name)
        licence = licence_of.get(name, known.licence if known else None)
        if licence is None and name != UNNAMED:
            problems.append(f"source {name!r} has no known licence: give it with --licence {name}=TEXT")
        sources.append(Source(name, Path(folder), weight, licence, known.kind if known else "unknown"))
    named = {s.name for s in sources}
    for option, given in (("--weight", weight_of), ("--licence", licence_of)):
        for name in sorted(set(given) - named):
            problems.append(f"{option} {name}=...: no source is named {name!r}")
    if not sources and not problems:
        problems.append("no source: give a parts folder (DIR or NAME=DIR)")
    if problems:
        raise CsgptError("dataset sources: " + "; ".join(problems))
    return sources


def copies(weight: float, seed: int, key: str) -> int:
    """How many times a train pair of a source of ``weight`` is written (see the module's notes)."""
    whole = math.floor(weight)
    fraction = weight - whole
    if fraction == 0.0:
        return whole
    draw = int(hashlib.sha256(f"{seed}:{key}".encode()).hexdigest()[:13], 16) / 16**13
    return whole + (draw < fraction)
