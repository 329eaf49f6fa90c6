"""Running GEOUNED on one STEP file (FreeCAD must be importable: see ``make convert-env``)."""

from __future__ import annotations

import contextlib
import io
import logging
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from csgpt.errors import CsgptError

__all__ = ["DEFAULT_SETTINGS", "FALLBACK_SETTINGS", "GeounedError", "GeounedSettings", "run_geouned"]


class GeounedError(CsgptError):
    """GEOUNED (or FreeCAD under it) failed on a file."""


@dataclass(frozen=True)
class GeounedSettings:
    """A named set of GEOUNED's ``Options`` and ``Tolerances`` (GEOUNED's defaults where not given).

    Attributes:
        name: what the manifest calls it.
        options: keyword arguments of ``geouned.Options``.
        tolerances: keyword arguments of ``geouned.Tolerances`` (lengths in mm).
    """

    name: str
    options: dict[str, Any] = field(default_factory=dict)
    tolerances: dict[str, Any] = field(default_factory=dict)


DEFAULT_SETTINGS = GeounedSettings("default")
"""GEOUNED as it comes."""

FALLBACK_SETTINGS = (GeounedSettings("all-faces", tolerances={"min_area": 1e-6}),)
"""Tried in turn when the cells of the settings before fail verification.

``all-faces``: GEOUNED leaves faces under ``min_area`` (0.01 mm^2) out of a cell's definition,
and the cell then reaches past that face into its neighbours. A thin sliver of its splitting
(0.0015 mm^3 between planes 0.18 mm apart on ABC part 00004765) loses its two big sides and
comes out unbounded, and the part's box closes it into a slab across other cells; a cell with
one small side (0.0065 mm^2 on ABC part 00005213) overlaps the next cell by a sliver. Keeping
faces down to 1e-6 mm^2 keeps every cell on its side (ABC parts 00001906, 00004765, 00005213
and 00009939).
"""


def run_geouned(step_path: str | Path, settings: GeounedSettings = DEFAULT_SETTINGS) -> str:
    """Decompose a STEP file into cells with GEOUNED; returns its OpenMC script (in cm).

    Raises:
        GeounedError: FreeCAD or GEOUNED are missing, or GEOUNED failed on this file.
    """
    try:
        from geouned import CadToCsg, Options, Settings, Tolerances
    except ImportError as e:
        raise GeounedError(f"GEOUNED is not importable ({e}); run `make convert-env`") from None
    logging.getLogger("general_logger").setLevel(logging.ERROR)
    with tempfile.TemporaryDirectory(prefix="csgpt-geouned-") as work:
        quiet = io.StringIO()
        try:
            with contextlib.redirect_stdout(quiet), contextlib.redirect_stderr(quiet):
                converter = CadToCsg(
                    settings=Settings(outPath=work, voidGen=False),
                    options=Options(**settings.options),
                    tolerances=Tolerances(**settings.tolerances),
                )
                converter.load_step_file(filename=str(step_path), spline_surfaces="stop")
                converter.start()
                converter.export_csg(geometryName="part", outFormat=("openmc_py",))
        except Exception as e:  # GEOUNED raises anything; the message is what the manifest keeps
            raise GeounedError(f"GEOUNED failed: {type(e).__name__}: {e}") from None
        script = Path(work) / "part.py"
        if not script.is_file():
            raise GeounedError("GEOUNED wrote no OpenMC script")
        return script.read_text(encoding="utf-8")
