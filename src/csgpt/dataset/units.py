"""The parts a dataset is built of: each source's converted parts read, moved to the origin and deduplicated.

A unit is a part or a sub-part: what gets orderings and pairs. A bad part never stops the build;
it is left out as :class:`Skipped`, with its reason.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from csgpt.convert.convert import PART_LIMITS
from csgpt.convert.runner import MANIFEST, read_manifest
from csgpt.csg.cells import Cell
from csgpt.dataset.canonical import at_origin, signature
from csgpt.dataset.sources import Source
from csgpt.errors import CsgptError
from csgpt.script import read_script_file

__all__ = ["Skipped", "Unit", "deduplicated", "load_parts", "load_sources"]


@dataclass(frozen=True)
class Skipped:
    """A part (or a manifest line: ``part_id`` None) left out of the dataset, and why."""

    part_id: str | None
    reason: str
    source: str | None = None


@dataclass(frozen=True)
class Unit:
    """A part or a sub-part: what gets orderings and pairs."""

    source: Source
    part_id: str
    cells: tuple[Cell, ...]
    subpart: str = ""
    source_cells: tuple[int, ...] | None = None  # a sub-part's cells, as indices into the source part
    edges: tuple[tuple[int, int], ...] | None = None  # a sub-part's contacts, known from its source part

    @property
    def name(self) -> str:
        """The part id, with ``~`` and the sub-part's name for a sub-part."""
        return self.part_id + (f"~{self.subpart}" if self.subpart else "")

    @property
    def key(self) -> str:
        return f"{self.source.name}/{self.name}"

    def ref(self) -> dict[str, str]:
        return {"source": self.source.name, "part_id": self.part_id, "subpart": self.subpart}


def load_parts(
    parts_dir: str | Path, skipped: list[Skipped] | None = None, steps: dict[str, str] | None = None
) -> list[tuple[str, tuple[Cell, ...]]]:
    """The converted parts of a ``csgpt convert`` folder, by part id.

    Args:
        parts_dir: the folder.
        skipped: where to record the parts and manifest lines left out, with their reasons: a
            manifest line that cannot be read, a part id that is no file name, a part file that
            is missing or that the script reader refuses (under the converter's
            :data:`~csgpt.convert.convert.PART_LIMITS`). Without it, the first such part raises.
        steps: where to record the STEP file each converted part came from, by part id.

    Raises:
        CsgptError: the folder has no manifest; without ``skipped``, a bad part.
    """
    folder = Path(parts_dir)
    if not (folder / MANIFEST).is_file():
        raise CsgptError(f"{folder}: no {MANIFEST}; make the parts with `csgpt convert STEP... -o {folder}`")
    problems: list[str] = []
    records = read_manifest(folder, problems)
    bad = [Skipped(None, p) for p in problems]
    parts = {}
    for r in records:
        if r["status"] != "converted":
            continue
        pid = r["part_id"]
        if steps is not None:
            steps[pid] = str(r["source"])
        if Path(pid).name != pid or pid in ("", ".", ".."):
            bad.append(Skipped(pid, f"{folder / MANIFEST}: part id {pid!r} is not a file name"))
            continue
        try:
            parts[pid] = read_script_file(folder / f"{pid}.py", PART_LIMITS).cells
        except CsgptError as e:
            bad.append(Skipped(pid, str(e)))
    if skipped is None and bad:
        raise CsgptError(bad[0].reason)
    if skipped is not None:
        skipped.extend(bad)
    return sorted(parts.items())


def load_sources(
    sources: Sequence[Source], skipped: list[Skipped], steps: dict[str, dict[str, str]]
) -> list[tuple[Source, str, tuple[Cell, ...]]]:
    """Every source's parts, moved to the origin, in source order then by part id (and into
    ``steps``, per source, the STEP file each came from)."""
    found = []
    for source in sources:
        mine: list[Skipped] = []
        for pid, cells in load_parts(source.path, mine, steps.setdefault(source.name, {})):
            try:
                found.append((source, pid, at_origin(cells)))
            except (CsgptError, ValueError, ArithmeticError) as e:  # a part the canonical form cannot take
                mine.append(Skipped(pid, f"cannot be moved to the origin: {type(e).__name__}: {e}"))
        skipped.extend(Skipped(s.part_id, s.reason, source.name) for s in mine)
    return found


def deduplicated(
    units: list[tuple[Unit, str | None]], skipped: list[Skipped]
) -> tuple[list[Unit], list[dict[str, Any]]]:
    """The units that are no copy of an earlier one, and the copies with what they copy."""
    kept: list[Unit] = []
    duplicates: list[dict[str, Any]] = []
    first: dict[str, Unit] = {}
    for unit, sig in units:
        if sig is None:
            try:
                sig = signature(unit.cells)
            except (CsgptError, ValueError, ArithmeticError) as e:
                skipped.append(Skipped(unit.part_id, f"has no signature: {type(e).__name__}: {e}", unit.source.name))
                continue
        if sig in first:
            duplicates.append({**unit.ref(), "duplicate_of": first[sig].ref()})
        else:
            first[sig] = unit
            kept.append(unit)
    return kept, duplicates
