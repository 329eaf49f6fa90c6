"""Reading the OpenMC script that GEOUNED writes, without running it.

GEOUNED writes one ``openmc.Cell`` per CAD solid whose region is a union of intersections of
half-spaces; each intersection is one of our cells. Its surfaces may be of any OpenMC kind
(spheres, cones, tori for parts the filter rejects), so every ``openmc.<Kind>(...)`` with
numeric keywords is read, and kinds the core does not model are kept by name for the report.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import SURFACE_TYPES, Surface
from csgpt.errors import CsgptError

__all__ = ["GeounedScript", "UnknownSurface", "read_geouned_script"]

_CELL_NAME = re.compile(r'^(C\d+ = openmc\.Cell\()name=".*?", (region=)', re.MULTILINE)
"""A cell's name as GEOUNED writes it: the CAD solid's label in quotes it does not escape (a
label ``Hub 1/4"`` written as ``name="/Hub 1/4""``). Names carry nothing the conversion uses."""


@dataclass(frozen=True)
class UnknownSurface:
    """A surface of a kind the core does not model (a sphere, a cone, a torus...)."""

    kind: str


@dataclass(frozen=True)
class GeounedScript:
    """The solids of a GEOUNED script, each a list of cells, in GEOUNED's units (cm).

    Attributes:
        solids: per CAD solid, its cells (the terms of its region's union).
        unknown: surface kinds that appeared and that the core does not model, by name.
    """

    solids: tuple[tuple[Cell, ...], ...]
    unknown: tuple[str, ...]


class _Unsupported(Exception):
    def __init__(self, kind: str) -> None:
        self.kind = kind


def _number(node: ast.expr) -> float:
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return -_number(node.operand)
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        return float(node.value)
    raise ValueError("not a number")


def _terms(node: ast.expr, op: type) -> list[ast.expr]:
    """The operands of a chain of one binary operator (``a | b | c``), without recursion."""
    out, stack = [], [node]
    while stack:
        n = stack.pop()
        if isinstance(n, ast.BinOp) and isinstance(n.op, op):
            stack += [n.right, n.left]
        else:
            out.append(n)
    return out


def read_geouned_script(text: str, source: str = "<geouned>") -> GeounedScript:
    """Read GEOUNED's ``openmc_py`` output.

    Raises:
        CsgptError: the text has a construct GEOUNED does not write (the message names the line).
    """
    text = _CELL_NAME.sub(r"\1\2", text)
    try:
        module = ast.parse(text, filename=source)
    except (SyntaxError, ValueError) as e:
        raise CsgptError(f"{source}: GEOUNED output does not parse: {e}") from None
    surfaces: dict[str, Surface | UnknownSurface] = {}
    solids: list[tuple[Cell, ...]] = []
    unknown: dict[str, None] = {}

    def fail(node: ast.AST, what: str) -> CsgptError:
        return CsgptError(f"{source}:{getattr(node, 'lineno', 1)}: unexpected GEOUNED output: {what}")

    def halfspace(node: ast.expr) -> Halfspace:
        if not (isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.UAdd, ast.USub))):
            raise fail(node, "a region term that is not +S or -S")
        if not (isinstance(node.operand, ast.Name) and node.operand.id in surfaces):
            raise fail(node, "a region that names an undefined surface")
        surface = surfaces[node.operand.id]
        if isinstance(surface, UnknownSurface):
            raise _Unsupported(surface.kind)
        return Halfspace(surface, 1 if isinstance(node.op, ast.UAdd) else -1)

    for stmt in module.body:
        if isinstance(stmt, (ast.Import, ast.Expr)):
            continue
        if not (isinstance(stmt, ast.Assign) and len(stmt.targets) == 1 and isinstance(stmt.targets[0], ast.Name)):
            raise fail(stmt, type(stmt).__name__)
        call = stmt.value
        if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Attribute)):
            raise fail(stmt, "an assignment that is not an openmc call")
        kind, name = call.func.attr, stmt.targets[0].id
        keywords = {kw.arg: kw.value for kw in call.keywords if kw.arg is not None}
        if kind == "Geometry":
            continue
        if kind == "Cell":
            if "region" not in keywords:
                raise fail(stmt, "a cell without a region")
            cells = []
            try:
                for term in _terms(keywords["region"], ast.BitOr):
                    cells.append(Cell(tuple(halfspace(h) for h in _terms(term, ast.BitAnd))))
            except _Unsupported as e:
                unknown[e.kind] = None
                continue
            solids.append(tuple(cells))
            continue
        try:
            params = {k: _number(v) for k, v in keywords.items() if k not in ("boundary_type", "name", "surface_id")}
        except ValueError:
            raise fail(stmt, f"a non-numeric parameter of {kind}") from None
        cls = SURFACE_TYPES.get(kind)
        try:
            surfaces[name] = cls(**params) if cls is not None else UnknownSurface(kind)
        except TypeError:
            surfaces[name] = UnknownSurface(kind)
    return GeounedScript(tuple(solids), tuple(unknown))
