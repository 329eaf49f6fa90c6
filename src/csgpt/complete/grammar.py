"""The grammar of a completion, for constrained decoding: what the model may write after an input.

A completion of an input with ``n`` surfaces and ``m`` cells is, in the script format
(:mod:`csgpt.script.writer`), a run of lines ``S<n+1> = openmc.<Type>(...)`` and
``C<m+1> = openmc.Cell(region=...)`` that ends after a cell line. A plain grammar cannot count,
so this one is unrolled over the two counters the format has: ``k`` new surfaces defined so far
and ``j`` cells written so far. In state ``(k, j)`` the next line is either the definition of
surface ``S<n+k+1>`` or cell ``C<m+j+1>``, whose region may name only ``S1 .. S<n+k>``. So the
model can neither refer to an undefined surface, nor define one twice, nor misnumber a line, and
it can stop only after a cell. What the grammar leaves to the geometric checks: whether a new
surface is used, and whether the cells are sound.

Numbers are written as the writer writes them: fixed point, at most :data:`DECIMALS` decimals
without trailing zeros (``40.0``, ``12.5``), at most ``integer_digits`` before the point; radii
are positive. A tilted plane ``Plane(a=..., b=..., c=..., d=...)`` is in the writer's canonical
form (:func:`csgpt.script.writer.canonical_surface`) as far as a grammar can say it: each normal
component at most 1 in size, the first non-zero one positive, at least two of them non-zero (a
plane across an axis is that axis's plane); that the normal has unit length is left to the
checks. The bounds (:class:`GrammarLimits`) also stop an undertrained model from running
to the token limit.
"""

from __future__ import annotations

from dataclasses import dataclass

from csgpt.script.lines import SURFACE_KEYWORDS
from csgpt.script.writer import DECIMALS

__all__ = ["AXIS_SURFACES", "SURFACE_FIELDS", "GrammarLimits", "completion_grammar", "number_rules", "quoted"]

AXIS_SURFACES: dict[str, tuple[str, ...]] = {
    kind: SURFACE_KEYWORDS[kind] for kind in ("XPlane", "YPlane", "ZPlane", "XCylinder", "YCylinder", "ZCylinder")
}
"""The axis-aligned surfaces a completion may define, with their keywords in the writer's order."""

SURFACE_FIELDS: dict[str, tuple[str, ...]] = {**AXIS_SURFACES, "Plane": SURFACE_KEYWORDS["Plane"]}
"""Every surface a completion may define: the axis-aligned ones and the tilted plane."""


@dataclass(frozen=True)
class GrammarLimits:
    """How much one completion may write.

    Attributes:
        max_new_surfaces: surfaces a completion may define.
        max_cells: cells a completion may have.
        max_halfspaces: half-spaces per cell.
        integer_digits: digits before the decimal point of a number.
    """

    max_new_surfaces: int = 40
    max_cells: int = 9
    max_halfspaces: int = 16
    integer_digits: int = 5

    def __post_init__(self) -> None:
        for name in ("max_new_surfaces", "max_cells", "max_halfspaces", "integer_digits"):
            if getattr(self, name) < 1:
                raise ValueError(f"GrammarLimits.{name} must be at least 1")


def quoted(text: str) -> str:
    """A text as a literal of the grammar."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def number_rules(limits: GrammarLimits) -> list[str]:
    """The rules of numbers as the script writes them: ``integer``, ``fraction``, ``number``, ``positive``, ``unit``."""
    more = limits.integer_digits - 1
    fraction = f'("0" | [0-9]{{0,{DECIMALS - 1}}} [1-9])'
    return [
        f'integer ::= "0" | [1-9] [0-9]{{0,{more}}}' if more else 'integer ::= "0" | [1-9]',
        f"fraction ::= {fraction}",
        'number ::= "-"? integer "." fraction',
        (f'positive ::= [1-9] [0-9]{{0,{more}}} "." fraction' if more else 'positive ::= [1-9] "." fraction')
        + f' | "0." [0-9]{{0,{DECIMALS - 1}}} [1-9]',
        # a normal component: 0 < |n| <= 1; ``unit`` is the positive one
        f'unit ::= "0." [0-9]{{0,{DECIMALS - 1}}} [1-9] | "1.0"',
        'component ::= "-"? unit',
    ]


def _plane_rule() -> str:
    """The tilted plane: the first non-zero component positive, at least two non-zero."""
    a, b, c, d = (f'"{key}="' for key in SURFACE_FIELDS["Plane"])
    tail = f'", " {d} number ")"'
    return "plane ::= " + " | ".join(
        [
            f'"Plane(" {a} unit ", " {b} component ", " {c} ("0.0" | component) {tail}',
            f'"Plane(" {a} unit ", " {b} "0.0, " {c} component {tail}',
            f'"Plane(" {a} "0.0, " {b} unit ", " {c} component {tail}',
        ]
    )


def _surface_rule() -> str:
    choices = []
    for kind, keys in AXIS_SURFACES.items():
        args = ' ", " '.join(f'"{key}=" {"positive" if key == "r" else "number"}' for key in keys)
        choices.append(f'"{kind}(" {args} ")"')
    return "surface ::= " + " | ".join([*choices, "plane"])


def completion_grammar(input_surfaces: int, input_cells: int, limits: GrammarLimits = GrammarLimits()) -> str:
    """The EBNF grammar (xgrammar's dialect) of a completion of an input with these counts.

    Args:
        input_surfaces: surfaces the input defines (``S1 .. S<n>``).
        input_cells: cells the input has (``C1 .. C<m>``).
        limits: the most a completion may write.

    Raises:
        ValueError: negative counts.
    """
    if input_surfaces < 0 or input_cells < 0:
        raise ValueError("an input has at least zero surfaces and cells")
    n, m, lim = input_surfaces, input_cells, limits
    rules = [*number_rules(lim), _plane_rule(), _surface_rule()]
    for k in range(lim.max_new_surfaces + 1):
        names = [f"S{i}" for i in range(1, n + k + 1)]
        if names:
            rules.append(f"ref{k} ::= " + " | ".join(quoted(s) for s in reversed(names)))
            more = f' (" & " half{k}){{0,{lim.max_halfspaces - 1}}}' if lim.max_halfspaces > 1 else ""
            rules.append(f'half{k} ::= ("+" | "-") ref{k}')
            rules.append(f"region{k} ::= half{k}{more}")
    rules.append("root ::= state0_0")
    for k in range(lim.max_new_surfaces + 1):
        for j in range(lim.max_cells):
            choices = []
            if k < lim.max_new_surfaces:
                choices.append(f'"S{n + k + 1} = openmc." surface "\\n" state{k + 1}_{j}')
            if n + k > 0:
                after = f" state{k}_{j + 1}?" if j + 1 < lim.max_cells else ""
                choices.append(f'"C{m + j + 1} = openmc.Cell(region=" region{k} ")\\n"{after}')
            rules.append(f"state{k}_{j} ::= " + " | ".join(choices))
    return "\n".join(rules) + "\n"
