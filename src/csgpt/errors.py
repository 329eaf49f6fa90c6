"""The exceptions csgpt raises: one hierarchy, each carrying what caused it."""

from __future__ import annotations

__all__ = ["CsgptError", "ScriptError", "UnsupportedSurfaceError", "GeometryError"]


class CsgptError(Exception):
    """Root of every error csgpt raises on purpose."""


class ScriptError(CsgptError):
    """A script that the safe reader refuses, with the place it refused it.

    Attributes:
        reason: what is wrong, in a few words.
        line: 1-based line of the offending construct.
        column: 1-based column of the offending construct.
        source: the file name, or ``"<script>"`` for text.
    """

    def __init__(self, reason: str, line: int, column: int, source: str = "<script>") -> None:
        self.reason = reason
        self.line = line
        self.column = column
        self.source = source
        super().__init__(f"{source}:{line}:{column}: {reason}")


class UnsupportedSurfaceError(CsgptError):
    """A surface that parses but that the exact checks do not handle (general planes, tilted cylinders)."""

    def __init__(self, surface: object) -> None:
        self.surface = surface
        super().__init__(
            f"unsupported surface {surface!r}: the checks handle only axis-aligned planes and axis-parallel cylinders"
        )


class GeometryError(CsgptError):
    """A part whose geometry cannot be checked as asked (for example the volume of an unbounded cell)."""
