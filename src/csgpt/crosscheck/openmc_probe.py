"""Ask real OpenMC (the C++ library via ``openmc.lib``) about a generated script.

Runs under a separate interpreter that has the ``openmc`` package; it uses only
the standard library, ``openmc`` and ``numpy`` (never ``csgpt``).

Interface: ``python openmc_probe.py`` reads one JSON object from stdin::

    {"script": "<OpenMC Python source>",
     "points": [[x, y, z], ...],
     "slices": [{"origin": [x, y, z], "width": [w, h],
                 "basis": "xy" | "xz" | "yz", "pixels": [nx, ny]}, ...]}

and writes one JSON object to stdout::

    {"openmc_version": "...",
     "cells": ["C1", null, ...],  # per point: cell OpenMC finds, null if none
     "overlaps": [N, ...]}        # per slice: pixels OpenMC flags as overlaps

On any exception it writes ``{"error": "<type>: <message>"}`` and exits 1.

The script is executed with ``exec``; its ``C<digits>`` variables holding an
``openmc.Cell`` become the (void) cells of the root universe, nothing else is
added.  OpenMC is initialised in ``plot`` run mode, which reads no nuclear
data.  Points go through ``openmc.lib.find_cell`` (direction +z, so a point on
a surface takes the side its normal's z-component points to: the -x/-y side of
x/y planes and the inside of z-cylinders, the +z side of z-planes).  Slices go
through ``openmc.lib.slice_data(show_overlaps=True)``, sampled at pixel
centres; pixels lying in two or more cells carry OpenMC's OVERLAP marker (-3)
in the instance and material fields.  All OpenMC output goes to stderr.
"""

import json
import os
import re
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import openmc
import openmc.lib

OVERLAP = -3  # openmc/src/plot.cpp: marker written into overlapping pixels


def script_cells(script: str) -> dict[str, openmc.Cell]:
    """Execute the script and return its C<n> cells in numeric order."""
    namespace: dict[str, Any] = {}
    exec(script, namespace)  # noqa: S102 - trusted, project-generated source
    names = [
        name for name, value in namespace.items() if re.fullmatch(r"C\d+", name) and isinstance(value, openmc.Cell)
    ]
    return {name: namespace[name] for name in sorted(names, key=lambda n: int(n[1:]))}


def find_cell(point: list[float], names: dict[int, str]) -> str | None:
    """Name of the cell OpenMC finds at a point, or None outside all cells."""
    try:
        cell, _ = openmc.lib.find_cell(point)
    except openmc.exceptions.GeometryError:
        return None
    return names[cell.id]


def count_overlaps(spec: dict[str, Any]) -> int:
    """Count the pixels of one slice that OpenMC flags as overlapping."""
    geom, _ = openmc.lib.slice_data(
        origin=spec["origin"],
        width=spec["width"],
        basis=spec["basis"],
        pixels=spec["pixels"],
        show_overlaps=True,
        include_properties=False,
    )
    return int(np.count_nonzero(np.any(geom == OVERLAP, axis=-1)))


def probe(request: dict[str, Any]) -> dict[str, Any]:
    """Build the model, initialise OpenMC and answer the request."""
    cells = script_cells(request["script"])
    if not cells:  # OpenMC's C++ would exit(-1) on an empty geometry
        raise ValueError("script defines no C<n> cells")
    names = {cell.id: name for name, cell in cells.items()}
    settings = openmc.Settings()
    settings.run_mode = "plot"  # geometry only: no nuclear data needed
    geometry = openmc.Geometry(list(cells.values()))
    model = openmc.Model(geometry=geometry, settings=settings)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "model.xml"
        model.export_to_model_xml(path)
        openmc.lib.init(args=[str(path)], output=False)
        try:
            return {
                "openmc_version": openmc.__version__,
                "cells": [find_cell(p, names) for p in request.get("points", [])],
                "overlaps": [count_overlaps(s) for s in request.get("slices", [])],
            }
        finally:
            openmc.lib.finalize()


def main() -> int:
    """Keep stdout for the JSON answer; everything else goes to stderr."""
    out = os.fdopen(os.dup(sys.stdout.fileno()), "w")
    sys.stdout.flush()
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    sys.stdout = sys.stderr
    try:
        answer, code = probe(json.load(sys.stdin)), 0
    except Exception as exc:  # noqa: BLE001 - report every failure as JSON
        answer, code = {"error": f"{type(exc).__name__}: {exc}"}, 1
    json.dump(answer, out)
    out.write("\n")
    out.close()
    return code


if __name__ == "__main__":
    sys.exit(main())
