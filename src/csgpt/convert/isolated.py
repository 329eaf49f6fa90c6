"""Converting one STEP file in a worker process, for callers that must survive FreeCAD crashing.

``csgpt complete`` and ``csgpt serve`` convert a single file on request; they go through the
same worker pool as ``csgpt convert`` (:func:`csgpt.convert.runner.convert_all`), so a crash or
hang in FreeCAD costs that file only, within the options' time limit. A file converted once is
read from :mod:`csgpt.convert.cache` after that.
"""

from __future__ import annotations

import tempfile
from importlib.util import find_spec
from pathlib import Path

from csgpt.convert.cache import cached_part, keep_part
from csgpt.convert.convert import ConvertOptions
from csgpt.convert.runner import convert_all, read_manifest
from csgpt.csg.cells import Cell
from csgpt.errors import CsgptError
from csgpt.script import read_script_file
from csgpt.script.reader import Limits

__all__ = ["SINGLE_FILE", "convert_isolated"]

SINGLE_FILE = ConvertOptions(min_cells=1, max_cells=Limits().max_cells, time_limit=180.0, surfaces="planes")
"""Options for a single file on request: any number of cells the reader accepts, three minutes at
most, and tilted planes kept: a user's part has chamfers more often than not (most of KiCad's
models do), and every stage after the conversion takes tilted planes."""

WHAT_TO_DO = {
    "unsupported_surface": (
        "csgpt takes planes, tilted ones too, and cylinders whose axis is parallel to x, y or z; "
        "any other face (a fillet's torus, a cone, a sphere, a tilted cylinder, a free-form or revolved face) "
        "has no cell here: "
        "replace it in the CAD tool (a chamfer for a fillet, a straight hole for a countersink) and export again"
    ),
    "too_many_cells": "give a smaller part, or one piece of it, exported on its own",
    "timeout": "GEOUNED took too long on it: give a simpler part, or one piece of it",
    "unreadable": "export it again as STEP (AP203 or AP214) from the CAD tool",
}
"""What a user can do about a file that did not convert, by the manifest's reason (others: nothing to say)."""


def convert_isolated(
    path: str | Path, name: str | None = None, options: ConvertOptions = SINGLE_FILE
) -> tuple[Cell, ...]:
    """The verified cells of one STEP file (in mm, where the file put them), converted in a worker process.

    Args:
        path: the STEP file.
        name: what error messages call the file (default: its path).
        options: the conversion options.

    Raises:
        CsgptError: FreeCAD or GEOUNED is missing, or the file was rejected (with the converter's reason).
    """

    shown = name or str(path)
    kept = cached_part(Path(path), options)
    if kept is not None:
        try:
            return read_script_file(kept).cells
        except CsgptError:  # a kept file damaged since: convert again
            pass
    missing = [m for m in ("FreeCAD", "geouned") if find_spec(m) is None]  # looked up, not imported, here
    if missing:
        raise CsgptError(
            f"converting a STEP file needs FreeCAD and GEOUNED ({', '.join(missing)} missing): run `make convert-env`"
        )
    with tempfile.TemporaryDirectory(prefix="csgpt-convert-") as tmp:
        convert_all([path], tmp, options, workers=1, progress=False)
        records = read_manifest(tmp)
        if not records:
            raise CsgptError(f"{shown}: the converter left no record")
        record = records[-1]
        if record["status"] != "converted":
            detail = f": {record['detail']}" if record.get("detail") else ""
            for spelling in (str(Path(path).resolve()), str(path)):  # the manifest keeps the resolved path
                detail = detail.replace(spelling, shown)
            hint = f": {WHAT_TO_DO[record['reason']]}" if record["reason"] in WHAT_TO_DO else ""
            raise CsgptError(f"{shown}: the STEP file did not convert ({record['reason']}{detail}){hint}")
        cells = read_script_file(record["output"]).cells
        keep_part(Path(path), options, Path(record["output"]))
        return cells
