"""Reading scripts without executing them.

The reader walks Python's syntax tree and accepts only the constructs the writer produces
(:mod:`csgpt.script.writer`): ``import openmc``, assignments of ``openmc.<Surface>(...)``
with numeric keyword arguments to ``S<n>`` names, and of ``openmc.Cell(region=...)``, whose
region is an intersection of ``+S<n>`` / ``-S<n>``, to ``C<n>`` names. Anything else (other
imports, other calls, attribute access, loops, names it has not seen, absurd numbers, more
surfaces or cells than the limits, characters other than ASCII outside comments) is a
:class:`~csgpt.errors.ScriptError` naming the line and column. Nothing in the text is ever run. A
file is read only up to the size its characters could have within the limits, so a huge file (or
``/dev/zero``) is refused without being read whole; a UTF-8 byte-order mark is allowed.
"""

from __future__ import annotations

import ast
import math
import re
import threading
import warnings
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import SURFACE_TYPES, Surface
from csgpt.errors import ScriptError, abridged
from csgpt.script.header import read_header
from csgpt.script.lines import CELL_NAME, SURFACE_KEYWORDS, SURFACE_NAME
from csgpt.script.model import Script

__all__ = ["Limits", "read_completion", "read_completion_file", "read_script", "read_script_file", "read_text"]

LINE_BREAK = re.compile(r"\r\n|\r|\n")  # Python's line breaks, by which line numbers count
BOM = "\ufeff"
SMALLEST_DIRECTION = 1e-6
"""The least largest component of a plane's normal or a cylinder's axis: the script format writes
numbers to 6 decimals, so a direction any smaller would be written as zero."""
BYTES_PER_CHAR = 4  # the most bytes of one character in UTF-8


@dataclass(frozen=True)
class Limits:
    """What the reader refuses as absurd."""

    max_chars: int = 800_000
    max_surfaces: int = 2000
    max_cells: int = 400  # a real part of GEOUNED's: a few of KiCad's and ABC's have more than 100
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
        try:
            value = float(node.value)
        except OverflowError:  # an integer literal of hundreds of digits
            value = math.inf
        if not math.isfinite(value) or abs(value) > self.limits.max_abs_number:
            raise self.fail(
                f"{what} = {abridged(node.value)} is out of range (|x| <= {self.limits.max_abs_number:g})", node
            )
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
        allowed = SURFACE_KEYWORDS[kind]
        values: dict[str, float] = {}
        for kw in call.keywords:
            if kw.arg not in allowed:
                raise self.fail(f"openmc.{kind} takes {', '.join(allowed)}, not {abridged(kw.arg)}", kw.value)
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
            if max(abs(n) for n in normal) < SMALLEST_DIRECTION:
                raise self.fail(
                    f"openmc.{kind} has a direction too small to write at 6 decimals: make its largest "
                    f"component at least {SMALLEST_DIRECTION:g}"
                    + (" (scale a, b, c and d together)" if kind == "Plane" else ""),
                    call,
                )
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
                raise self.fail(f"surface {abridged(name)} is not defined", t.operand)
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
                raise self.fail(f"a cell must be named C<n>, not {abridged(target.id)}", target)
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
                raise self.fail(f"a surface must be named S<n>, not {abridged(target.id)}", target)
            if target.id in self.surfaces:
                raise self.fail(f"surface {target.id} is defined twice", target)
            if len(self.surfaces) >= self.limits.max_surfaces:
                raise self.fail(f"more than {self.limits.max_surfaces} surfaces", stmt)
            self.surfaces[target.id] = self.surface(kind, call)
            self.defined_here.add(target.id)
        else:
            raise self.fail(
                f"openmc.{abridged(kind)} is not allowed: use {', '.join(SURFACE_TYPES)} or Cell", call.func
            )


def _ascii_code(text: str, source: str) -> None:
    """Refuse a character other than ASCII before a line's comment.

    Python reads names in NFKC form, so a full-width ``Ｓ１`` would be taken for ``S1``; the
    format has no strings, so a ``#`` starts a comment or belongs to a statement refused anyway.
    """
    if text.isascii():
        return
    for number, line in enumerate(LINE_BREAK.split(text), start=1):
        code = line.split("#", 1)[0]
        if not code.isascii():
            column, char = next((i, c) for i, c in enumerate(code, start=1) if not c.isascii())
            raise ScriptError(
                f"character {char!r} (U+{ord(char):04X}) is not ASCII: write names, keywords and numbers "
                "in ASCII (only comments may hold other characters)",
                number,
                column,
                source,
            )


# CPython 3.11 keeps the AST converter's recursion depth in state shared by threads: parses at once can
# fail with "SystemError: AST constructor recursion depth mismatch" (the server reads answers from
# many threads), and warnings.catch_warnings is not thread-safe either. One parse at a time.
_PARSE_LOCK = threading.Lock()


def _parse(text: str, source: str, limits: Limits) -> ast.Module:
    if len(text) > limits.max_chars:
        raise ScriptError(f"script is {len(text)} characters, more than {limits.max_chars}", 1, 1, source)
    _ascii_code(text, source)
    try:
        with (
            _PARSE_LOCK,
            warnings.catch_warnings(),
        ):  # Python's own warnings on odd literals: the reader says what is wrong
            warnings.simplefilter("ignore", SyntaxWarning)
            return ast.parse(text, filename=source)
    except SyntaxError as e:
        raise ScriptError(f"syntax error: {e.msg}", e.lineno or 1, e.offset or 1, source) from None
    except (ValueError, RecursionError, MemoryError) as e:
        raise ScriptError(f"unreadable script: {e}", 1, 1, source) from None


def read_script(text: str, source: str = "<script>", limits: Limits = Limits()) -> Script:
    """Read a full script: header comments, ``import openmc``, surfaces and cells.

    Raises:
        ScriptError: the text is not a script of this format; the error names line and column.
    """
    text = text.removeprefix(BOM)
    module = _parse(text, source, limits)
    reader = _Reader(source, limits, {}, 0)
    for stmt in module.body:
        reader.statement(stmt, allow_import=True)
    if not reader.cells:
        raise ScriptError("the script defines no cell", 1, 1, source)
    reuse_names, note = read_header(text, source)
    for name, line, column in reuse_names:
        if name not in reader.surfaces:
            raise ScriptError(f"reuse surface {abridged(name)} is not defined", line, column, source)
    return Script(
        tuple(reader.cells),
        tuple(reader.surfaces[n] for n, _, _ in reuse_names),
        note,
        MappingProxyType(reader.surfaces),
    )


def read_text(path: str | Path, limits: Limits = Limits(), what: str = "script") -> str:
    """The UTF-8 text of a script file, read no further than the limits allow.

    At most ``limits.max_chars`` characters of UTF-8 (and a byte-order mark) are read, so a file
    too large for the limits, or one without end, is refused without being read whole.

    Raises:
        ScriptError: the file is missing, a folder, unreadable, too large or not UTF-8; it names the file.
    """
    p = Path(path)
    most = BYTES_PER_CHAR * limits.max_chars + len(BOM.encode())
    if p.is_dir():
        raise ScriptError(f"it is a folder: give the {what} file itself", 1, 1, str(p))
    try:
        with p.open("rb") as f:
            data = f.read(most + 1)
    except OSError as e:
        raise ScriptError(f"cannot read the {what}: {e.strerror or e}", 1, 1, str(p)) from None
    if len(data) > most:
        raise ScriptError(
            f"the {what} is over {most} bytes, more than {limits.max_chars} characters may take", 1, 1, str(p)
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        column = e.start - data.rfind(b"\n", 0, e.start)
        raise ScriptError(
            f"cannot read the {what}: byte 0x{data[e.start]:02x} is not UTF-8; save it as UTF-8 text",
            line,
            column,
            str(p),
        ) from None


def read_script_file(path: str | Path, limits: Limits = Limits()) -> Script:
    """Read a script from a file (see :func:`read_text`); the error names the file."""
    return read_script(read_text(path, limits), str(path), limits)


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
    text = text.removeprefix(BOM)
    module = _parse(text, source, limits)
    reader = _Reader(source, limits, dict(context.names), len(context.cells))
    for stmt in module.body:
        reader.statement(stmt, allow_import=False)
    if not reader.cells and not begun:
        raise ScriptError("the completion defines no cell", 1, 1, source)
    return Script(tuple(reader.cells), (), None, MappingProxyType(reader.surfaces))


def read_completion_file(path: str | Path, context: Script, limits: Limits = Limits()) -> Script:
    """Read a completion of ``context`` from a file (see :func:`read_text` and :func:`read_completion`).

    Raises:
        ScriptError: the file cannot be read, or the completion is refused; the error names the file.
    """
    return read_completion(read_text(path, limits, "completion"), context, str(path), limits)
