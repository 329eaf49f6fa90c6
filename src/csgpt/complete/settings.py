"""How a completion decodes: one frozen config, every field with its help, checked in one place.

:class:`DecodingConfig` is the single owner of the decoding settings: ``csgpt complete`` and
``csgpt evaluate`` make their flags from its fields (:func:`csgpt.cli.flags.add_config_flags`),
:func:`csgpt.complete.complete` takes it, and ``csgpt serve`` answers requests with it and sends
its defaults to the page (``GET /api/settings``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any

from csgpt.errors import CsgptError

__all__ = ["FIT_ROOM", "DecodingConfig", "flag_name"]

FIT_ROOM = 512
"""Tokens a prompt cut to fit the model leaves the completion (``complete(fit=True)``): half of
the shipped models' 1,024, so that a cut prompt is about as long as the longest inputs they were
trained on, with room left for the completion."""


def flag_name(name: str) -> str:
    """The command-line flag of a field: ``max_new_tokens`` -> ``--max-new-tokens``."""
    return "--" + name.replace("_", "-")


def _named(name: str) -> str:
    return f"{name} ({flag_name(name)})"


def _f(default: Any, help: str, **extra: Any) -> Any:
    return field(default=default, metadata={"help": help, **extra})


@dataclass(frozen=True)
class DecodingConfig:
    """The settings of one completion's search: how many candidates, how they are drawn, how long it may take."""

    num_candidates: int = _f(8, "candidates sampled in one batch; the most likely that passes every check wins")
    temperature: float = _f(0.8, "sampling temperature (0: one greedy candidate)")
    max_new_tokens: int = _f(768, "most tokens per candidate")
    seed: int = _f(0, "seed of the sampling: the same seed, input and model give the same candidates")
    redraws: int = _f(144, "cells a candidate may draw again after the checks reject them as written")
    time_limit: float = _f(
        60.0,
        "seconds the search may take (fitting the prompt, sampling and checks; reading and checking the input and "
        "loading the model not counted); "
        "when time is up the best candidate that passed so far is returned",
    )
    threads: int = _f(
        1,
        "CPU threads torch decodes with (0: torch's default, every core); 1 keeps a small model fast "
        "when other work shares the cores",
    )
    stepwise: bool = _f(
        True,
        "check each cell as it is written and draw a rejected one again (--whole: sample whole candidates "
        "and check them when they end, as the paper does)",
        off_flag="whole",
    )

    def problems(self, named: Callable[[str], str] | None = None) -> list[str]:
        """Every setting out of range (empty when all are fine).

        Args:
            named: how a message names a setting; by default its field and its flag,
                ``num_candidates (--num-candidates)``.
        """
        named = named or _named
        found = []
        if self.num_candidates < 1:
            found.append(f"{named('num_candidates')} must be at least 1, not {self.num_candidates}")
        if not (math.isfinite(self.temperature) and self.temperature >= 0):
            found.append(f"{named('temperature')} must be 0 or more, not {self.temperature}")
        if self.max_new_tokens < 1:
            found.append(f"{named('max_new_tokens')} must be at least 1, not {self.max_new_tokens}")
        if self.seed < 0:
            found.append(f"{named('seed')} must not be negative, not {self.seed}")
        if self.redraws < 0:
            found.append(f"{named('redraws')} must not be negative, not {self.redraws}")
        if not (math.isfinite(self.time_limit) and self.time_limit > 0):
            found.append(f"{named('time_limit')} must be a positive number of seconds, not {self.time_limit}")
        if self.threads < 0:
            found.append(f"{named('threads')} must be 0 (torch's default) or more, not {self.threads}")
        return found

    def check(self) -> None:
        """Raise once for every problem at the same time.

        Raises:
            CsgptError: the settings out of range, each with the flag that sets it.
        """
        found = self.problems()
        if found:
            raise CsgptError("; ".join(found))

    def with_changes(self, **changes: Any) -> DecodingConfig:
        """A copy with some fields replaced (not checked: call :meth:`check`).

        Raises:
            CsgptError: a name that is no decoding setting.
        """
        unknown = sorted(set(changes) - {f.name for f in fields(self)})
        if unknown:
            known = ", ".join(f.name for f in fields(self))
            raise CsgptError(f"unknown decoding settings: {', '.join(unknown)} (the settings are {known})")
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def describe(cls) -> dict[str, dict[str, Any]]:
        """Each field's default, help and flag, as the server sends them to the page."""
        default = cls()
        return {
            f.name: {
                "default": getattr(default, f.name),
                "help": f.metadata["help"],
                "flag": flag_name(f.metadata.get("off_flag", f.name)),
            }
            for f in fields(cls)
        }
