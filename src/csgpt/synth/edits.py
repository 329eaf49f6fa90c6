"""Edit triples: a part, an instruction, and the part after the edit, from the generator's families.

Triple ``i`` of seed ``s`` depends on ``(s, i)`` alone: its random stream picks a family among
those with edit kinds (:data:`~csgpt.synth.edit_kinds.EDIT_KINDS`) by the generator's weights,
draws parameters until they pass the family's checks, then tries the family's edit kinds in a
drawn order until one proposes a change whose edited parameters pass the family's checks as well
and make another solid. The change is one parameter path set to a new value
(:func:`apply_change`), and the instruction is written from it in several phrasings. Needs numpy only.
"""

from __future__ import annotations

import copy
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from csgpt.synth.edit_kinds import EDIT_KINDS, EditKind
from csgpt.synth.families import FAMILIES, ImpossiblePart, Params
from csgpt.synth.families.base import Draw

__all__ = ["EDIT_KINDS", "Edit", "apply_change", "draw_edit", "get_value", "make_edit"]

MAX_DRAWS = 100
"""Draws of a part a triple may try before it is recorded as failed."""

STREAM = 0xED17
"""Keeps the triples' random streams apart from the parts' (``csgpt synth`` draws part ``i`` from ``[s, i]``)."""

_STEP = re.compile(r"([a-z_]+)(?:\[(\d+|\*)\])?")


@dataclass(frozen=True)
class Edit:
    """One triple's parameters: a part, the change an instruction names, and the part after it.

    Attributes:
        family: the family's name.
        kind: the edit kind's name (``thickness``, ``remove_boss``).
        parameter: the path the change sets (see :func:`apply_change`).
        old: its value before (for ``[*]``, the first item's).
        new: its value after (``None``: the item is removed).
        before: the part's parameters.
        after: the edited part's parameters.
        instructions: the instruction in several phrasings, the plainest first.
    """

    family: str
    kind: str
    parameter: str
    old: Any
    new: Any
    before: Params
    after: Params
    instructions: tuple[str, ...]


def _steps(path: str) -> list[tuple[str, str | None]]:
    steps = []
    for piece in path.split("."):
        m = _STEP.fullmatch(piece)
        if m is None:
            raise ValueError(f"{path!r} is no parameter path (such as thickness, bosses[2].d, bosses[*].h)")
        steps.append((m[1], m[2]))
    return steps


def get_value(params: Params, path: str) -> Any:
    """The value at a parameter path (for ``[*]``, the first item's).

    Raises:
        ValueError: the path is malformed.
        KeyError, IndexError: the parameters have nothing there.
    """
    value: Any = params
    for key, index in _steps(path):
        value = value[key]
        if index is not None:
            value = value[0 if index == "*" else int(index)]
    return value


def apply_change(params: Params, path: str, new: Any) -> Params:
    """A copy of ``params`` with the value at ``path`` set to ``new``.

    A path is keys joined by dots, each optionally indexing a list: ``thickness``, ``bosses[2].d``;
    ``bosses[*].h`` sets every item's ``h``; ``bosses[2]`` with ``new`` ``None`` removes that item.

    Raises:
        ValueError: the path is malformed.
        KeyError, IndexError: the parameters have nothing there.
    """
    out = copy.deepcopy(params)
    steps = _steps(path)
    holders: list[Any] = [out]
    for key, index in steps[:-1]:
        holders = [h[key] for h in holders]
        if index is not None:
            holders = [x for h in holders for x in (h if index == "*" else [h[int(index)]])]
    key, index = steps[-1]
    for h in holders:
        if index is None:
            h[key] = new
        elif index == "*":
            h[key] = [new] * len(h[key])
        elif new is None:
            del h[key][int(index)]
        else:
            h[key][int(index)] = new
    return out


def make_edit(family: str, params: Params, kind: EditKind, d: Draw) -> Edit | None:
    """The edit ``kind`` proposes for this part, or ``None`` where it proposes none, the edited
    parameters fail the family's checks, or they make the same solid."""
    proposal = kind.propose(params, d)
    if proposal is None:
        return None
    after = apply_change(params, proposal.parameter, proposal.new)
    f = FAMILIES[family]
    if f.problems(after) or f.recipe(after) == f.recipe(params):
        return None
    old = get_value(params, proposal.parameter)
    return Edit(family, kind.name, proposal.parameter, old, proposal.new, params, after, proposal.instructions)


def draw_edit(seed: int, index: int) -> Edit:
    """Triple ``index`` of ``seed``: a checked part, and a checked edit of it.

    Raises:
        ImpossiblePart: no part in :data:`MAX_DRAWS` draws had an edit that passed the checks.
    """
    rng = np.random.default_rng([seed, index, STREAM])
    names = list(EDIT_KINDS)
    weights = np.array([FAMILIES[n].weight for n in names])
    family = names[int(rng.choice(len(names), p=weights / weights.sum()))]
    d, kinds = Draw(rng), EDIT_KINDS[family]
    params: Params = {}
    for _ in range(MAX_DRAWS):
        params = FAMILIES[family].sample(rng)
        if FAMILIES[family].problems(params):
            continue
        for k in rng.permutation(len(kinds)):
            edit = make_edit(family, params, kinds[int(k)], d)
            if edit is not None:
                return edit
    raise ImpossiblePart(family, params, [f"no part in {MAX_DRAWS} draws had an edit that passed the checks"])
