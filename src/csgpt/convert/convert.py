"""Converting one STEP file into a verified part: the function every executor runs.

The steps, each of which either passes or rejects the file with its reason:

1. screen the STEP file's text (:mod:`csgpt.convert.step_text`): faces that the surface filter
   does not keep and that the text proves are an unsupported surface, named by kind, in
   milliseconds (the paper's ``aligned`` keeps axis-aligned planes and axis-parallel cylinders,
   ``planes`` tilted planes as well);
2. read the STEP with the CAD kernel (unreadable file; a part whose size or place the script
   format cannot hold, as a wrong length unit makes it, is out of range; faces the filter does
   not keep, where the text left them to the kernel, are an unsupported surface);
3. decompose it with GEOUNED (GEOUNED error) and read GEOUNED's script without running it;
4. turn the cells into mm with axis-aligned surfaces where GEOUNED's auxiliary planes allow;
5. drop cells of no volume (GEOUNED leaves slivers; an unbounded cell is a bad cell), then
   count the cells (too few, too many);
6. verify: every cell bounded and non-empty, no two cells overlapping, and the cells' total
   volume equal to the CAD solid's within the tolerance (volume mismatch, overlap, bad cell);
7. where verification fails, repair what the CAD solid proves wrong in GEOUNED's cells
   (:mod:`csgpt.convert.geouned_repair`) and verify again; where that fails too, start again
   at step 3 with GEOUNED's next fallback settings
   (:data:`csgpt.convert.geouned_run.FALLBACK_SETTINGS`). The manifest records which
   settings and repairs gave the accepted cells, and how the settings before them failed.

The cells are verified as the part's script holds them (its numbers rounded), and the script is
written only once it reads back through the script reader (:data:`PART_LIMITS`) as those very
cells (else the reader refused it); nothing is written for a rejected one.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args

from csgpt.cad.checks import KernelCells, cell_volumes, check_cells, open_sides
from csgpt.convert.geouned_cells import project_cells
from csgpt.convert.geouned_repair import continue_tangent_faces, separate_solids
from csgpt.convert.geouned_run import (
    DEFAULT_SETTINGS,
    FALLBACK_SETTINGS,
    GeounedError,
    GeounedSettings,
    run_geouned,
)
from csgpt.convert.geouned_script import GeounedScript, read_geouned_script
from csgpt.convert.step_file import SUPPORTED_FACES, StepSolid, read_step, union_volume, unsupported_faces
from csgpt.convert.step_text import scan_step
from csgpt.csg import tolerances
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import XPlane, YPlane, ZPlane
from csgpt.errors import CsgptError, ScriptError
from csgpt.script import read_script, write_script
from csgpt.script.reader import Limits

__all__ = [
    "MIN_SIZE",
    "PART_LIMITS",
    "REASONS",
    "Reason",
    "SURFACE_FILTERS",
    "Status",
    "ConversionRecord",
    "ConvertOptions",
    "Surfaces",
    "convert_one",
    "part_id",
]

Surfaces = Literal["aligned", "planes"]
"""A surface filter: the face kinds a part may have (see :data:`csgpt.convert.step_file.SUPPORTED_FACES`)."""

SURFACE_FILTERS: tuple[Surfaces, ...] = get_args(Surfaces)

PART_LIMITS = Limits(max_chars=2_000_000, max_surfaces=5000, max_cells=1000)
"""The script reader's limits for a part file: every part the converter writes reads back under
them, and the dataset builder reads parts with them. Numbers keep the reader's default bound."""

MIN_SIZE = 0.1
"""The smallest part (mm across) the converter takes: smaller, its cells come near the volume
tolerance (1e-6 mm^3) and the script format's 6 decimals. A part that small, or one that reaches
past the reader's bound on numbers, has a wrong length unit more often than not."""

Reason = Literal[
    "unreadable",
    "out_of_range",
    "unsupported_surface",
    "geouned_error",
    "too_few_cells",
    "too_many_cells",
    "bad_cell",
    "overlap",
    "volume_mismatch",
    "reader_refused",
    "timeout",
    "crash",
]
"""A reason a file can be rejected for, as the manifest spells it."""

REASONS: tuple[Reason, ...] = get_args(Reason)
"""Every reason a file can be rejected for."""

Status = Literal["converted", "rejected"]
"""What became of an input file, as the manifest spells it."""

SOLIDS_OVERLAP = 1e-6
"""A STEP file's solids overlap when their union is smaller than their sum by this, relative (the
kernel's volumes are good to about 1e-9)."""

RETRIED = ("bad_cell", "overlap", "volume_mismatch")
"""Failures of verification after which GEOUNED runs again with the next fallback settings."""


@dataclass(frozen=True)
class ConvertOptions:
    """How to convert.

    Attributes:
        min_cells: fewest cells a part may have (the paper: 2).
        max_cells: most cells a part may have (the paper: 10).
        volume_tolerance: largest relative difference between the cells' and the CAD volume.
        time_limit: seconds one file may take before it is rejected as a time-out.
        surfaces: the surface filter: ``aligned`` (the paper's: axis-aligned planes and
            axis-parallel cylinders) or ``planes`` (tilted planes too, with axis-parallel cylinders).
    """

    min_cells: int = 2
    max_cells: int = 10
    volume_tolerance: float = 1e-3
    time_limit: float = 120.0
    surfaces: Surfaces = "aligned"

    def problems(self) -> list[str]:
        """What is wrong with the options (nothing: an empty list), every problem at once."""
        found = []
        if self.min_cells < 1:
            found.append("min_cells must be at least 1")
        if self.max_cells < self.min_cells:
            found.append("max_cells must be at least min_cells")
        if self.max_cells > PART_LIMITS.max_cells:
            found.append(f"max_cells must be at most {PART_LIMITS.max_cells}, the most cells a part file may hold")
        if not self.volume_tolerance > 0:
            found.append("volume_tolerance must be positive")
        if not self.time_limit > 0:
            found.append("time_limit must be positive")
        if self.surfaces not in SUPPORTED_FACES:
            found.append(f"surfaces must be one of {', '.join(SUPPORTED_FACES)}, not {self.surfaces!r}")
        return found


@dataclass
class ConversionRecord:
    """One line of the manifest: what became of one input file."""

    source: str
    part_id: str
    status: Status
    reason: Reason | None = None
    detail: str = ""
    cells: int | None = None
    cad_volume: float | None = None
    csg_volume: float | None = None
    seconds: float = 0.0
    geouned_seconds: float = 0.0
    output: str | None = None
    faces: dict[str, int] = field(default_factory=dict)
    geouned_settings: str | None = None  # the GEOUNED settings whose cells were accepted
    repairs: list[str] = field(default_factory=list)  # what was repaired in GEOUNED's cells
    screened: bool = False  # rejected from the STEP file's text, its faces counted there, before the kernel read it

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def part_id(path: str | Path) -> str:
    """A stable id for an input file: its stem and the start of its content's hash."""
    p = Path(path)
    digest = hashlib.sha256(p.read_bytes()).hexdigest()[:10] if p.is_file() else "0" * 10
    return f"{p.stem}-{digest}"


class _Rejected(Exception):
    def __init__(self, reason: Reason, detail: str, cells: int | None = None) -> None:
        self.reason, self.detail, self.cells = reason, detail, cells


@dataclass
class _Accepted:
    cells: tuple[Cell, ...]
    csg_volume: float
    cad_volume: float
    notes: list[str]
    repairs: list[str]


def _box_cell(box: tuple[list[float], list[float]]) -> Cell:
    """The solid's bounding box as a cell."""
    planes = (XPlane, YPlane, ZPlane)
    return Cell(
        tuple(Halfspace(planes[a](box[0][a]), 1) for a in range(3))
        + tuple(Halfspace(planes[a](box[1][a]), -1) for a in range(3))
    )


def _within_box(cells: tuple[Cell, ...], box: tuple[list[float], list[float]], kernel: KernelCells) -> tuple[Cell, ...]:
    """GEOUNED drops a cell's planes that its solid's bounding box makes redundant, which can leave
    the cell open; the box's planes close it again (only on the axes where the cell is open)."""
    planes = (XPlane, YPlane, ZPlane)
    out = []
    for cell, sides in zip(cells, open_sides(cells, kernel)):
        extra = [Halfspace(planes[axis](box[0 if low else 1][axis]), 1 if low else -1) for axis, low in sides]
        out.append(Cell(cell.halfspaces + tuple(extra)) if extra else cell)
    return tuple(out)


def _without_empty_cells(
    cells: tuple[Cell, ...], solids: tuple[int, ...], box: tuple[list[float], list[float]], kernel: KernelCells
) -> tuple[tuple[Cell, ...], tuple[int, ...], list[str]]:
    """The cells closed by the solid's box and less those of no volume (GEOUNED leaves slivers),
    each with the CAD solid it comes from, and a note of what was dropped."""
    volumes = cell_volumes(cells, kernel)
    if any(math.isinf(v) for v in volumes):
        cells = _within_box(cells, box, kernel)
        volumes = cell_volumes(cells, kernel)
    unbounded = [i + 1 for i, v in enumerate(volumes) if math.isinf(v)]
    if unbounded:
        raise _Rejected("bad_cell", f"cells {unbounded} of GEOUNED's output are unbounded", len(cells))
    keep = [v > tolerances.VOLUME for v in volumes]
    notes = [f"dropped {keep.count(False)} empty cells of GEOUNED's output"] if not all(keep) else []
    return (
        tuple(c for c, k in zip(cells, keep) if k),
        tuple(s for s, k in zip(solids, keep) if k),
        notes,
    )


def _verify(cells: Sequence[Cell], cad_volume: float, options: ConvertOptions, kernel: KernelCells) -> float:
    """Check the cells against the CAD solid; returns their total volume."""
    report = check_cells(cells, kernel, contacts=False)
    bad = [i + 1 for i, (v, b) in enumerate(zip(report.volumes, report.bounded)) if not b or v <= 0.0]
    if bad:
        raise _Rejected("bad_cell", f"cells {bad} are unbounded or empty")
    if report.overlaps:
        (i, j), v = next(iter(report.overlaps.items()))
        raise _Rejected("overlap", f"{len(report.overlaps)} overlapping pairs, e.g. C{i + 1}-C{j + 1} by {v:.4g} mm^3")
    total = sum(report.volumes)
    if abs(total - cad_volume) > options.volume_tolerance * cad_volume:
        raise _Rejected("volume_mismatch", f"cells {total:.6g} mm^3 against CAD {cad_volume:.6g} mm^3")
    return total


def _screen(source: str | Path, options: ConvertOptions, record: ConversionRecord) -> None:
    """Refuse at once a file whose text proves faces that the surface filter does not keep: the
    kernel's read of it takes twenty times as long and more (see :mod:`csgpt.convert.step_text`)."""
    text = scan_step(source)
    if text is not None and (unsupported := text.unsupported(options.surfaces)):
        record.faces, record.screened = dict(text.faces), True
        raise _Rejected("unsupported_surface", ", ".join(unsupported))


def _check_size(step: StepSolid) -> None:
    """Refuse at once a part that the script format cannot hold (see :data:`MIN_SIZE`)."""
    low, high = step.box
    reach = max(abs(v) for v in (*low, *high))
    limit = PART_LIMITS.max_abs_number
    if reach > limit:
        raise _Rejected(
            "out_of_range",
            f"the part reaches {reach:.4g} mm from the origin, past the script format's {limit:g} mm: "
            "check the STEP file's length unit",
        )
    size = max(h - lo for lo, h in zip(low, high))
    if size < MIN_SIZE:
        raise _Rejected(
            "out_of_range",
            f"the part is {size:.4g} mm across, less than {MIN_SIZE:g} mm: check the STEP file's length unit",
        )


def _read_back(cells: Sequence[Cell], source: str) -> tuple[str, tuple[Cell, ...]]:
    """The part's script and the cells the script reader reads from it (under :data:`PART_LIMITS`).

    Raises:
        _Rejected: the reader refuses the script (``reader_refused``).
    """

    try:
        text = write_script(cells)
        return text, read_script(text, source, PART_LIMITS).cells
    except (ScriptError, ValueError) as e:
        raise _Rejected("reader_refused", f"the part's script does not read back: {e}", len(cells)) from None


def _as_written(cells: Sequence[Cell]) -> tuple[Cell, ...]:
    """The cells as the part's script holds them (numbers rounded, planes as the writer puts
    them): the cells verified are the cells written."""
    return _read_back(cells, "<part>")[1] if cells else ()


def _script_of(cells: Sequence[Cell], out: Path) -> str:
    """The part's script, once it reads back as the very cells verified.

    Raises:
        _Rejected: the reader refuses it, or reads other cells (``reader_refused``).
    """
    text, read = _read_back(cells, str(out))
    if read != tuple(cells):
        changed = next((i for i, (a, b) in enumerate(zip(read, cells)) if a != b), min(len(read), len(cells)))
        raise _Rejected("reader_refused", f"the part's script reads back with another cell C{changed + 1}", len(cells))
    return text


def _count(cells: Sequence[Cell], options: ConvertOptions) -> None:
    if len(cells) < options.min_cells:
        raise _Rejected("too_few_cells", f"{len(cells)} cells, fewer than {options.min_cells}", len(cells))
    if len(cells) > options.max_cells:
        raise _Rejected("too_many_cells", f"{len(cells)} cells, more than {options.max_cells}", len(cells))


def _repair(
    cells: tuple[Cell, ...], solids: tuple[int, ...], step: StepSolid, kernel: KernelCells
) -> tuple[tuple[Cell, ...], float, list[str]]:
    """The repairs the CAD solid proves (see :mod:`csgpt.convert.geouned_repair`): the cells, the
    volume they must have, and what was repaired (nothing: the cells as they were)."""
    repairs = []
    cad_volume = step.volume
    if step.solids > 1:
        union = union_volume(step)
        if step.volume - union > SOLIDS_OVERLAP * step.volume:
            found, _, cut = separate_solids(cells, solids, kernel)
            cells, cad_volume = tuple(found), union
            repairs.append(
                f"the STEP's {step.solids} solids overlap by {step.volume - union:.6g} mm^3: the part is their "
                f"union of {union:.6g} mm^3, and {cut} cells were cut where cells of two solids overlap"
            )
    extended, added = continue_tangent_faces(cells, step.shape, kernel)
    if added:
        cells = tuple(extended)
        repairs.append(f"added {added} corners beside cylinder faces that continue into tangent planes")
    return cells, cad_volume, repairs


def _attempt(
    source: str | Path, step: StepSolid, settings: GeounedSettings, options: ConvertOptions, record: ConversionRecord
) -> _Accepted:
    """GEOUNED's cells for the file under one set of settings, verified (repaired where the CAD proves it)."""
    t = time.perf_counter()
    try:
        text = run_geouned(source, settings)
    except GeounedError as e:
        raise _Rejected("geouned_error", str(e)) from None
    finally:
        record.geouned_seconds += time.perf_counter() - t
    script = read_geouned_script(text, str(source))
    if script.unknown:
        raise _Rejected("unsupported_surface", "GEOUNED used " + ", ".join(script.unknown))
    try:
        return _verified(script, step, options)
    except CsgptError as e:  # a check that cannot be made on these cells
        raise _Rejected("bad_cell", str(e)) from None


def _verified(script: GeounedScript, step: StepSolid, options: ConvertOptions) -> _Accepted:
    """The script's cells in mm, less empty ones, verified (repaired where the CAD proves it)."""
    solids = [project_cells(solid) for solid in script.solids]
    cells = _as_written([c for solid in solids for c in solid])
    labels = tuple(k for k, solid in enumerate(solids) for _ in solid)
    kernel = KernelCells((*cells, _box_cell(step.box)))
    cells, labels, notes = _without_empty_cells(cells, labels, step.box, kernel)
    _count(cells, options)
    try:
        return _Accepted(cells, _verify(cells, step.volume, options, kernel), step.volume, notes, [])
    except _Rejected as failure:
        repaired, cad_volume, repairs = _repair(cells, labels, step, kernel)
        if not repairs:
            raise _Rejected(failure.reason, "; ".join([*notes, failure.detail]), len(cells)) from None
        try:
            _count(repaired, options)
            return _Accepted(repaired, _verify(repaired, cad_volume, options, kernel), cad_volume, notes, repairs)
        except _Rejected as again:
            detail = "; ".join([*notes, failure.detail, "after repair (" + "; ".join(repairs) + "): " + again.detail])
            raise _Rejected(again.reason, detail, len(repaired)) from None


def _first_accepted(
    source: str | Path, step: StepSolid, options: ConvertOptions, record: ConversionRecord
) -> tuple[_Accepted, GeounedSettings, list[tuple[GeounedSettings, _Rejected]]]:
    """The first GEOUNED settings whose cells pass, the cells, and how the settings before failed.

    Raises:
        _Rejected: every settings failed (with the first failure's reason, and every detail), or
            one failed for a reason that other settings do not mend.
    """
    failures: list[tuple[GeounedSettings, _Rejected]] = []
    for settings in (DEFAULT_SETTINGS, *FALLBACK_SETTINGS):
        try:
            return _attempt(source, step, settings, options, record), settings, failures
        except _Rejected as r:
            failures.append((settings, r))
            if r.reason not in RETRIED:
                break
    first = failures[0][1]
    record.cells = first.cells
    if len(failures) == 1:
        raise first
    raise _Rejected(first.reason, "; ".join(f"{s.name} settings: {r.reason}: {r.detail}" for s, r in failures))


def convert_one(
    source: str | Path, output_dir: str | Path, options: ConvertOptions = ConvertOptions()
) -> ConversionRecord:
    """Convert one STEP file; writes ``<output_dir>/<part_id>.py`` when it passes every check."""
    start = time.perf_counter()
    record = ConversionRecord(str(source), part_id(source), "rejected")
    try:
        _screen(source, options, record)
        try:
            step = read_step(source)
        except CsgptError as e:
            raise _Rejected("unreadable", str(e)) from None
        record.faces = dict(step.faces)
        record.cad_volume = step.volume
        _check_size(step)
        unsupported = unsupported_faces(step, options.surfaces)
        if unsupported:
            raise _Rejected("unsupported_surface", ", ".join(unsupported))
        accepted, settings, failures = _first_accepted(source, step, options, record)
        cells = accepted.cells
        record.geouned_settings, record.repairs = settings.name, accepted.repairs
        record.cells, record.cad_volume, record.csg_volume = len(cells), accepted.cad_volume, accepted.csg_volume
        earlier = [f"{s.name} settings: {r.reason}: {r.detail}" for s, r in failures]
        record.detail = "; ".join([*accepted.notes, *earlier])
        out = Path(output_dir) / f"{record.part_id}.py"
        text = _script_of(cells, out)
        tmp = out.with_suffix(".tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(out)  # atomic: a part file is whole or absent
        record.status, record.output = "converted", str(out)
    except _Rejected as r:
        record.reason, record.detail = r.reason, "; ".join(d for d in (record.detail, r.detail) if d)
    except CsgptError as e:  # a check that cannot be made on these cells
        record.reason, record.detail = "bad_cell", str(e)
    except Exception as e:  # any other failure costs this file only, and is recorded
        record.reason, record.detail = "crash", f"{type(e).__name__}: {e}"
    record.seconds = time.perf_counter() - start
    return record
