"""Converting one STEP file into a verified part: the function every executor runs.

The steps, each of which either passes or rejects the file with its reason:

1. read the STEP with the CAD kernel (unreadable file; faces that are not axis-aligned planes
   or axis-parallel cylinders are an unsupported surface, named by kind);
2. decompose it with GEOUNED (GEOUNED error) and read GEOUNED's script without running it;
3. turn the cells into mm with axis-aligned surfaces where GEOUNED's auxiliary planes allow;
4. drop cells of no volume (GEOUNED leaves slivers; an unbounded cell is a bad cell), then
   count the cells (too few, too many);
5. verify: every cell bounded and non-empty, no two cells overlapping, and the cells' total
   volume equal to the CAD solid's within the tolerance (volume mismatch, overlap, bad cell).

A converted part is written as a script; nothing is written for a rejected one.
"""

from __future__ import annotations

import hashlib
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from csgpt.convert.geouned_cells import project_cells
from csgpt.convert.geouned_run import GeounedError, run_geouned
from csgpt.convert.geouned_script import read_geouned_script
from csgpt.convert.step_file import read_step, unsupported_faces
from csgpt.csg import tolerances
from csgpt.csg.cells import Cell, Halfspace
from csgpt.csg.surfaces import XPlane, YPlane, ZPlane
from csgpt.errors import CsgptError

__all__ = ["ConvertOptions", "ConversionRecord", "REASONS", "convert_one", "part_id"]

REASONS = (
    "unreadable",
    "unsupported_surface",
    "geouned_error",
    "too_few_cells",
    "too_many_cells",
    "bad_cell",
    "overlap",
    "volume_mismatch",
    "timeout",
    "crash",
)
"""Every reason a file can be rejected for, as the manifest spells it."""


@dataclass(frozen=True)
class ConvertOptions:
    """How to convert.

    Attributes:
        min_cells: fewest cells a part may have (the paper: 2).
        max_cells: most cells a part may have (the paper: 10).
        volume_tolerance: largest relative difference between the cells' and the CAD volume.
        time_limit: seconds one file may take before it is rejected as a time-out.
    """

    min_cells: int = 2
    max_cells: int = 10
    volume_tolerance: float = 1e-3
    time_limit: float = 120.0


@dataclass
class ConversionRecord:
    """One line of the manifest: what became of one input file."""

    source: str
    part_id: str
    status: str  # "converted" or "rejected"
    reason: str | None = None
    detail: str = ""
    cells: int | None = None
    cad_volume: float | None = None
    csg_volume: float | None = None
    seconds: float = 0.0
    geouned_seconds: float = 0.0
    output: str | None = None
    faces: dict[str, int] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def part_id(path: str | Path) -> str:
    """A stable id for an input file: its stem and the start of its content's hash."""
    p = Path(path)
    digest = hashlib.sha256(p.read_bytes()).hexdigest()[:10] if p.is_file() else "0" * 10
    return f"{p.stem}-{digest}"


class _Rejected(Exception):
    def __init__(self, reason: str, detail: str) -> None:
        self.reason, self.detail = reason, detail


def _within_box(cells: tuple[Cell, ...], box: tuple[list[float], list[float]]) -> tuple[Cell, ...]:
    """GEOUNED drops a cell's planes that its solid's bounding box makes redundant, which can leave
    the cell open; the box's planes close it again (only on the axes where the cell is open)."""
    from csgpt.convert.verify import open_sides

    planes = (XPlane, YPlane, ZPlane)
    out = []
    for cell, sides in zip(cells, open_sides(cells)):
        extra = [Halfspace(planes[axis](box[0 if low else 1][axis]), 1 if low else -1) for axis, low in sides]
        out.append(Cell(cell.halfspaces + tuple(extra)) if extra else cell)
    return tuple(out)


def _without_empty_cells(
    cells: tuple[Cell, ...], box: tuple[list[float], list[float]], record: ConversionRecord
) -> tuple[Cell, ...]:
    """The cells closed by the solid's box and less those of no volume (GEOUNED leaves slivers)."""
    from csgpt.convert.verify import cell_volumes

    volumes = cell_volumes(cells)
    if any(math.isinf(v) for v in volumes):
        cells = _within_box(cells, box)
        volumes = cell_volumes(cells)
    unbounded = [i + 1 for i, v in enumerate(volumes) if math.isinf(v)]
    if unbounded:
        raise _Rejected("bad_cell", f"cells {unbounded} of GEOUNED's output are unbounded")
    kept = tuple(c for c, v in zip(cells, volumes) if v > tolerances.VOLUME)
    if len(kept) < len(cells):
        record.detail = f"dropped {len(cells) - len(kept)} empty cells of GEOUNED's output"
    return kept


def _verify(cells: tuple[Cell, ...], cad_volume: float, options: ConvertOptions) -> float:
    """Check the cells against the CAD solid; returns their total volume."""
    from csgpt.convert.verify import check_cells

    report = check_cells(cells)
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


def convert_one(
    source: str | Path, output_dir: str | Path, options: ConvertOptions = ConvertOptions()
) -> ConversionRecord:
    """Convert one STEP file; writes ``<output_dir>/<part_id>.py`` when it passes every check."""
    from csgpt.script.writer import write_script

    start = time.perf_counter()
    record = ConversionRecord(str(source), part_id(source), "rejected")
    try:
        try:
            step = read_step(source)
        except CsgptError as e:
            raise _Rejected("unreadable", str(e)) from None
        record.faces = dict(step.faces)
        record.cad_volume = step.volume
        unsupported = unsupported_faces(step)
        if unsupported:
            raise _Rejected("unsupported_surface", ", ".join(unsupported))
        t = time.perf_counter()
        try:
            text = run_geouned(source)
        except GeounedError as e:
            raise _Rejected("geouned_error", str(e)) from None
        finally:
            record.geouned_seconds = time.perf_counter() - t
        script = read_geouned_script(text, str(source))
        if script.unknown:
            raise _Rejected("unsupported_surface", "GEOUNED used " + ", ".join(script.unknown))
        cells = tuple(c for solid in script.solids for c in project_cells(solid))
        cells = _without_empty_cells(cells, step.box, record)
        record.cells = len(cells)
        if len(cells) < options.min_cells:
            raise _Rejected("too_few_cells", f"{len(cells)} cells, fewer than {options.min_cells}")
        if len(cells) > options.max_cells:
            raise _Rejected("too_many_cells", f"{len(cells)} cells, more than {options.max_cells}")
        record.csg_volume = _verify(cells, step.volume, options)
        out = Path(output_dir) / f"{record.part_id}.py"
        tmp = out.with_suffix(".tmp")
        tmp.write_text(write_script(cells), encoding="utf-8")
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
