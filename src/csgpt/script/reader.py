"""Reading scripts without executing them.

The reader walks Python's syntax tree and accepts only the constructs the writer produces
(:mod:`csgpt.script.writer`): ``import openmc``, assignments of ``openmc.<Surface>(...)``
with numeric keyword arguments to ``S<n>`` names, and of ``openmc.Cell(region=...)``, whose
region is an intersection of ``+S<n>`` / ``-S<n>``, to ``C<n>`` names. Anything else (other
imports, other calls, attribute access, loops, names it has not seen, absurd numbers, more
surfaces or cells than the limits) is a :class:`~csgpt.errors.ScriptError` naming the line
and column. Nothing in the text is ever run.
"""

from __future__ import annotations

import ast
import math
import re
from dataclasses import dataclass, fields
from pathlib import Path
from types import MappingProxyType

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import SURFACE_TYPES, Surface
from csgpt.errors import ScriptError
from csgpt.script.model import Script

__all__ = ["Limits", "read_completion", "read_script", "read_script_file"]

SURFACE_NAME = re.compile(r"S[1-9][0-9]*")
CELL_NAME = re.compile(r"C[1-9][0-9]*")
HEADER = re.compile(r"#\s*(reuse|text):(.*)")


@dataclass(frozen=True)
class Limits:
    """What the reader refuses as absurd."""

    max_chars: int = 200_000
    max_surfaces: int = 500
    max_cells: int = 100
    max_halfspaces_per_cell: int = 64
    max_abs_number: float = 1e6


class _Reader:
    def __init__(self, source: str, limits: Limits, names: dict[str, Surface], cells: int) -> None:
        self.source = source
        self.limits = limits
        self.surfaces = dict(names)
        self.defined_here: set[str] = set()
        self.cell_names: set[str] = {f"C{i + 1}" for i in range(cells)}
        self.cells: list[Cell] = []

    def fail(self, reason: str, node: ast.AST | None = None, line: int = 1, column: int = 1) -> ScriptError:
        if node is not None:
            line, column = getattr(node, "lineno", line), getattr(node, "col_offset", column - 1) + 1
        return ScriptError(reason, line, column, self.source)

    def number(self, node: ast.expr, what: str) -> float:
        negative = False
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            negative = isinstance(node.op, ast.USub)
            node = node.operand
        if (
            not isinstance(node, ast.Constant)
            or isinstance(node.value, bool)
            or not isinstance(node.value, (int, float))
        ):
            raise self.fail(f"{what} must be a number", node)
        value = float(node.value)
        if not math.isfinite(value) or abs(value) > self.limits.max_abs_number:
            raise self.fail(f"{what} = {node.value!r} is out of range (|x| <= {self.limits.max_abs_number:g})", node)
        return -value if negative else value

    def call_of(self, node: ast.expr) -> tuple[str, ast.Call]:
        if not (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and isinstance(node.func.value, ast.Name)
            and node.func.value.id == "openmc"
        ):
            raise self.fail("expected a call openmc.<Surface>(...) or openmc.Cell(...)", node)
        if node.args:
            raise self.fail("arguments must be given by keyword", node.args[0])
        return node.func.attr, node

    def surface(self, kind: str, call: ast.Call) -> Surface:
        cls = SURFACE_TYPES[kind]
        allowed = [f.name for f in fields(cls)]
        values: dict[str, float] = {}
        for kw in call.keywords:
            if kw.arg not in allowed:
                raise self.fail(f"openmc.{kind} takes {', '.join(allowed)}, not {kw.arg}", kw.value)
            values[kw.arg] = self.number(kw.value, f"{kind} {kw.arg}")
        surface: Surface = cls(**values)
        if hasattr(surface, "r") and not surface.r > 0:
            raise self.fail(f"{kind} radius must be positive", call)
        if kind in ("Plane", "Cylinder"):
            normal = [
                values.get(k, getattr(surface, k)) for k in (("a", "b", "c") if kind == "Plane" else ("dx", "dy", "dz"))
            ]
            if not any(normal):
                raise self.fail(f"openmc.{kind} needs a non-zero direction", call)
        return surface

    def region(self, node: ast.expr) -> tuple[Halfspace, ...]:
        terms: list[ast.expr] = []
        stack = [node]
        while stack:  # flatten a & b & c without recursion
            n = stack.pop()
            if isinstance(n, ast.BinOp) and isinstance(n.op, ast.BitAnd):
                stack += [n.right, n.left]
            else:
                terms.append(n)
            if len(terms) + len(stack) > self.limits.max_halfspaces_per_cell:
                raise self.fail(f"a cell may have at most {self.limits.max_halfspaces_per_cell} half-spaces", node)
        halfspaces = []
        for t in terms:
            if not (
                isinstance(t, ast.UnaryOp)
                and isinstance(t.op, (ast.UAdd, ast.USub))
                and isinstance(t.operand, ast.Name)
            ):
                raise self.fail("a region is an intersection of +S<n> and -S<n> joined by &", t)
            name = t.operand.id
            if name not in self.surfaces:
                raise self.fail(f"surface {name} is not defined", t.operand)
            halfspaces.append(Halfspace(self.surfaces[name], 1 if isinstance(t.op, ast.UAdd) else -1))
        return tuple(halfspaces)

    def statement(self, stmt: ast.stmt, allow_import: bool) -> None:
        if isinstance(stmt, ast.Import):
            if not allow_import:
                raise self.fail("a completion must not import anything", stmt)
            if [(a.name, a.asname) for a in stmt.names] != [("openmc", None)]:
                raise self.fail("only 'import openmc' is allowed", stmt)
            return
        if not (isinstance(stmt, ast.Assign) and len(stmt.targets) == 1 and isinstance(stmt.targets[0], ast.Name)):
            raise self.fail(f"unexpected {type(stmt).__name__.lower()} statement: only S<n> = ... and C<n> = ...", stmt)
        target = stmt.targets[0]
        kind, call = self.call_of(stmt.value)
        if kind == "Cell":
            if not CELL_NAME.fullmatch(target.id):
                raise self.fail(f"a cell must be named C<n>, not {target.id}", target)
            if target.id in self.cell_names:
                raise self.fail(f"cell {target.id} is defined twice", target)
            if [kw.arg for kw in call.keywords] != ["region"]:
                raise self.fail("openmc.Cell takes exactly one argument, region=", call)
            if len(self.cells) >= self.limits.max_cells:
                raise self.fail(f"more than {self.limits.max_cells} cells", stmt)
            self.cells.append(Cell(self.region(call.keywords[0].value)))
            self.cell_names.add(target.id)
        elif kind in SURFACE_TYPES:
            if not SURFACE_NAME.fullmatch(target.id):
                raise self.fail(f"a surface must be named S<n>, not {target.id}", target)
            if target.id in self.surfaces:
                raise self.fail(f"surface {target.id} is defined twice", target)
            if len(self.surfaces) >= self.limits.max_surfaces:
                raise self.fail(f"more than {self.limits.max_surfaces} surfaces", stmt)
            self.surfaces[target.id] = self.surface(kind, call)
            self.defined_here.add(target.id)
        else:
            raise self.fail(f"openmc.{kind} is not allowed: use {', '.join(SURFACE_TYPES)} or Cell", call.func)


def _parse(text: str, source: str, limits: Limits) -> ast.Module:
    if len(text) > limits.max_chars:
        raise ScriptError(f"script is {len(text)} characters, more than {limits.max_chars}", 1, 1, source)
    try:
        return ast.parse(text, filename=source)
    except SyntaxError as e:
        raise ScriptError(f"syntax error: {e.msg}", e.lineno or 1, e.offset or 1, source) from None
    except (ValueError, RecursionError, MemoryError) as e:
        raise ScriptError(f"unreadable script: {e}", 1, 1, source) from None


def _header(text: str, source: str) -> tuple[list[tuple[str, int, int]], str | None]:
    """Reuse names (with line and column) and text from the leading comment lines."""
    reuse: list[tuple[str, int, int]] = []
    note = None
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.startswith("#"):
            break
        m = HEADER.fullmatch(line.rstrip())
        if m and m.group(1) == "reuse":
            start = line.index(":") + 1
            for word in m.group(2).split():
                column = line.index(word, start) + 1
                start = column + len(word) - 1
                if not SURFACE_NAME.fullmatch(word):
                    raise ScriptError(f"reuse line names {word!r}, not a surface S<n>", number, column, source)
                reuse.append((word, number, column))
        elif m:
            note = m.group(2).strip()
    return reuse, note


def read_script(text: str, source: str = "<script>", limits: Limits = Limits()) -> Script:
    """Read a full script: header comments, ``import openmc``, surfaces and cells.

    Raises:
        ScriptError: the text is not a script of this format; the error names line and column.
    """
    module = _parse(text, source, limits)
    reader = _Reader(source, limits, {}, 0)
    for stmt in module.body:
        reader.statement(stmt, allow_import=True)
    if not reader.cells:
        raise ScriptError("the script defines no cell", 1, 1, source)
    reuse_names, note = _header(text, source)
    for name, line, column in reuse_names:
        if name not in reader.surfaces:
            raise ScriptError(f"reuse surface {name} is not defined", line, column, source)
    return Script(
        tuple(reader.cells),
        tuple(reader.surfaces[n] for n, _, _ in reuse_names),
        note,
        MappingProxyType(reader.surfaces),
    )


def read_script_file(path: str | Path, limits: Limits = Limits()) -> Script:
    """Read a script from a file; the error names the file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ScriptError(f"cannot read the script: {e}", 1, 1, str(p)) from None
    return read_script(text, str(p), limits)


def read_completion(
    text: str, context: Script, source: str = "<completion>", limits: Limits = Limits(), *, begun: bool = False
) -> Script:
    """Read a completion that continues ``context``: it may use the context's surface names.

    Args:
        begun: read the beginning of a completion, which may have no cell yet.

    Returns:
        A script holding only the completion's cells; ``names`` holds every surface name in
        scope (the context's and the completion's).

    Raises:
        ScriptError: the completion is malformed, redefines a context name, or uses an undefined one.
    """
    module = _parse(text, source, limits)
    reader = _Reader(source, limits, dict(context.names), len(context.cells))
    for stmt in module.body:
        reader.statement(stmt, allow_import=False)
    if not reader.cells and not begun:
        raise ScriptError("the completion defines no cell", 1, 1, source)
    return Script(tuple(reader.cells), (), None, MappingProxyType(reader.surfaces))
