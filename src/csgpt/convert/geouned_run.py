"""Running GEOUNED on one STEP file (FreeCAD must be importable: see ``make convert-env``)."""

from __future__ import annotations

import contextlib
import io
import logging
import tempfile
from pathlib import Path

from csgpt.errors import CsgptError

__all__ = ["GeounedError", "run_geouned"]


class GeounedError(CsgptError):
    """GEOUNED (or FreeCAD under it) failed on a file."""


def run_geouned(step_path: str | Path) -> str:
    """Decompose a STEP file into cells with GEOUNED; returns its OpenMC script (in cm).

    Raises:
        GeounedError: FreeCAD or GEOUNED are missing, or GEOUNED failed on this file.
    """
    try:
        from geouned import CadToCsg, Settings
    except ImportError as e:
        raise GeounedError(f"GEOUNED is not importable ({e}); run `make convert-env`") from None
    logging.getLogger("general_logger").setLevel(logging.ERROR)
    with tempfile.TemporaryDirectory(prefix="csgpt-geouned-") as work:
        quiet = io.StringIO()
        try:
            with contextlib.redirect_stdout(quiet), contextlib.redirect_stderr(quiet):
                converter = CadToCsg(settings=Settings(outPath=work, voidGen=False))
                converter.load_step_file(filename=str(step_path), spline_surfaces="stop")
                converter.start()
                converter.export_csg(geometryName="part", outFormat=("openmc_py",))
        except Exception as e:  # GEOUNED raises anything; the message is what the manifest keeps
            raise GeounedError(f"GEOUNED failed: {type(e).__name__}: {e}") from None
        script = Path(work) / "part.py"
        if not script.is_file():
            raise GeounedError("GEOUNED wrote no OpenMC script")
        return script.read_text(encoding="utf-8")
