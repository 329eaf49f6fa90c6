"""The registry of families: each family's name, functions, weight and summary, and the check of a part."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from csgpt.synth.families import blocks, brackets, plates, turned
from csgpt.synth.families.base import Draw, ImpossiblePart, Params, Recipe

__all__ = ["FAMILIES", "Family", "check"]


@dataclass(frozen=True)
class Family:
    """A kind of part: how to draw its parameters, check them and list its solids.

    Attributes:
        name: the name the manifest records.
        draw: round-millimetre parameters from a :class:`Draw`.
        problems: why parameters cannot be made; empty when they can.
        recipe: the boxes and cylinders to add and cut, in order.
        weight: how often the generator picks this family, relative to the others.
        summary: one line for a person.
    """

    name: str
    draw: Callable[[Draw], Params]
    problems: Callable[[Params], list[str]]
    recipe: Callable[[Params], Recipe]
    weight: float
    summary: str

    def sample(self, rng: np.random.Generator) -> Params:
        """Parameters drawn from ``rng`` (not yet checked: see :func:`check`)."""
        return self.draw(Draw(rng))


FAMILIES: dict[str, Family] = {
    f.name: f
    for f in (
        Family(
            "plate",
            plates.plate_draw,
            plates.plate_problems,
            plates.plate_recipe,
            1.5,
            "a plate with counterbored through holes, sometimes a slot",
        ),
        Family(
            "shaft",
            turned.shaft_draw,
            turned.shaft_problems,
            turned.shaft_recipe,
            2.0,
            "a stepped shaft, sometimes bored",
        ),
        Family(
            "flange",
            turned.flange_draw,
            turned.flange_problems,
            turned.flange_recipe,
            1.2,
            "a flange with a hub, a bore, a bolt circle and sometimes a spigot",
        ),
        Family(
            "standoff",
            turned.standoff_draw,
            turned.standoff_problems,
            turned.standoff_recipe,
            0.8,
            "a standoff: collar, body and stud with a blind or through hole",
        ),
        Family(
            "boss_plate",
            plates.boss_plate_draw,
            plates.boss_plate_problems,
            plates.boss_plate_recipe,
            1.5,
            "a plate with bosses of one height, some bored",
        ),
        Family(
            "feature_plate",
            plates.feature_plate_draw,
            plates.feature_plate_problems,
            plates.feature_plate_recipe,
            1.0,
            "a plate with a grid of bosses, blocks and counterbores",
        ),
        Family(
            "toy_brick",
            plates.toy_brick_draw,
            plates.toy_brick_problems,
            plates.toy_brick_recipe,
            1.0,
            "a toy brick with studs, solid or hollow",
        ),
        Family(
            "l_bracket",
            brackets.l_bracket_draw,
            brackets.l_bracket_problems,
            brackets.l_bracket_recipe,
            1.5,
            "an L bracket with holes and ribs",
        ),
        Family(
            "t_bracket",
            brackets.t_bracket_draw,
            brackets.t_bracket_problems,
            brackets.t_bracket_recipe,
            0.6,
            "a T bracket or I section with holes in the base",
        ),
        Family(
            "u_channel",
            brackets.u_channel_draw,
            brackets.u_channel_problems,
            brackets.u_channel_recipe,
            0.8,
            "a U or C channel, or an open tray, with holes",
        ),
        Family(
            "clevis",
            brackets.clevis_draw,
            brackets.clevis_problems,
            brackets.clevis_recipe,
            1.0,
            "a base with two lugs, a pin hole through them and sometimes a web between",
        ),
        Family(
            "slotted_block",
            blocks.slotted_block_draw,
            blocks.slotted_block_problems,
            blocks.slotted_block_recipe,
            0.8,
            "a block with slots along it and sometimes one across",
        ),
        Family(
            "stepped_block",
            blocks.stepped_block_draw,
            blocks.stepped_block_problems,
            blocks.stepped_block_recipe,
            1.5,
            "a block of steps, one way or both, sometimes drilled",
        ),
        Family(
            "pillow_block",
            blocks.pillow_block_draw,
            blocks.pillow_block_problems,
            blocks.pillow_block_recipe,
            0.8,
            "a pillow block: base, plinth, bored housing, bolt holes, sometimes a boss",
        ),
    )
}
"""Every family by name.

The weights shape the corpus's cells per part (as GEOUNED splits the parts) towards the paper's
Figure 4: many small parts, fewer large ones, every count from 2 to 10. Most families give 2 to 5
cells; shafts, stepped blocks and boss plates spread evenly up to 10. ``bench/synth_speed.py``
measures the result.
"""


def check(family: str, params: Params) -> Recipe:
    """The recipe of a part, after checking that its parameters can be made.

    Raises:
        ImpossiblePart: the family is unknown or the parameters cannot be made; it lists every reason.
    """
    if family not in FAMILIES:
        raise ImpossiblePart(family, params, [f"no such family; the families are {', '.join(FAMILIES)}"])
    try:
        problems = FAMILIES[family].problems(params)
    except (KeyError, TypeError, ValueError, ZeroDivisionError) as e:
        problems = [f"malformed parameters ({type(e).__name__}: {e})"]
    if problems:
        raise ImpossiblePart(family, params, problems)
    return FAMILIES[family].recipe(params)
