"""The exceptions csgpt raises: one hierarchy, each carrying what caused it."""

from __future__ import annotations

__all__ = ["CsgptError", "GeometryError", "ScriptError", "UnsupportedSurfaceError", "abridged"]

SHOWN_CHARS = 40
"""The most characters of a name or value from the input that a message repeats."""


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
    """A surface that parses but that the exact checks do not handle (cylinders along no axis)."""

    def __init__(self, surface: object) -> None:
        self.surface = surface
        super().__init__(
            f"unsupported surface {surface!r}: the exact checks handle planes (tilted ones too) and axis-parallel "
            "cylinders"
        )


class GeometryError(CsgptError):
    """A part whose geometry cannot be checked as asked (for example the volume of an unbounded cell)."""


def abridged(value: object, limit: int = SHOWN_CHARS) -> str:
    """A value from the input as a message shows it, cut to about ``limit`` characters.

    Printable text is shown as it is, anything else by its ``repr``; a huge integer by its number
    of digits (its repr may be refused, or be megabytes). Input never comes back whole.
    """
    if isinstance(value, int) and value.bit_length() > 3 * limit:
        return f"<an integer of about {int((value.bit_length() - 1) * 0.30103) + 1} digits>"
    shown = value if isinstance(value, str) and value.isprintable() else repr(value)
    if len(shown) <= limit:
        return shown
    return f"{shown[: limit - 3]}... ({len(shown)} characters)"
