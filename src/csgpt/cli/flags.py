"""Command-line flags made from a config dataclass: every field a flag, its help from the field.

A field's metadata holds its ``help``; ``flag`` renames its flag; a bool field whose default is
True and that has an ``off_flag`` becomes that one flag, which turns it off (``--whole`` for
``stepwise``); other bool fields become ``--name/--no-name``. Flags not given are left out of
the parsed namespace, so the caller knows which values the command line replaced.
"""

from __future__ import annotations

import argparse
import types
import typing
from collections.abc import Iterable
from dataclasses import fields
from typing import Any

from csgpt.complete.settings import flag_name

__all__ = ["add_config_flags", "given_fields"]


def _parse_type(hint: Any) -> tuple[Any, bool]:
    """The argparse type of a field's hint, and whether it is a bool."""
    args = typing.get_args(hint)
    if isinstance(hint, types.UnionType) or args:
        hint = next(a for a in args if a is not type(None))
    return hint, hint is bool


def add_config_flags(
    group: Any, config: type, defaults: object, *, label: str = "default", skip: Iterable[str] = ()
) -> None:
    """Add a flag for every field of the dataclass ``config`` to ``group`` (a parser or argument group).

    Args:
        group: where the flags go.
        config: the dataclass.
        defaults: an instance whose values the help shows as ``(label: value)``.
        label: what the help calls those values.
        skip: fields that get no flag.
    """
    hints = typing.get_type_hints(config)
    left_out = set(skip)
    for f in fields(config):
        if f.name in left_out:
            continue
        kind, is_bool = _parse_type(hints[f.name])
        default = getattr(defaults, f.name)
        if is_bool and "off_flag" in f.metadata:
            flag = flag_name(f.metadata["off_flag"])
            group.add_argument(
                flag, dest=f.name, action="store_false", default=argparse.SUPPRESS, help=f.metadata["help"]
            )
            continue
        flag = flag_name(f.metadata.get("flag", f.name))
        help_text = f"{f.metadata['help']} ({label}: {default})"
        if is_bool:
            group.add_argument(
                flag, dest=f.name, action=argparse.BooleanOptionalAction, default=argparse.SUPPRESS, help=help_text
            )
        else:
            group.add_argument(
                flag, dest=f.name, type=kind, default=argparse.SUPPRESS, metavar=f.name.upper(), help=help_text
            )


def given_fields(args: argparse.Namespace, config: type) -> dict[str, Any]:
    """The values of ``config``'s fields that the command line gave."""
    names = {f.name for f in fields(config)}
    return {k: v for k, v in vars(args).items() if k in names}
