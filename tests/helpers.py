"""Shared test helpers: folders of parts as `csgpt convert` writes them, and project-made STEP files."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

import pytest

from csgpt.csg.cells import Cell
from csgpt.script import write_script

SHARED_DATA = Path(__file__).resolve().parents[2] / "shared" / "data"


def write_parts_dir(folder: Path, parts: Mapping[str, Sequence[Cell]]) -> Path:
    """A parts folder with a manifest, as if `csgpt convert` had converted these parts."""
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / "manifest.jsonl").open("w") as manifest:
        for part_id, cells in parts.items():
            (folder / f"{part_id}.py").write_text(write_script(cells))
            manifest.write(json.dumps({"source": f"{part_id}.step", "part_id": part_id, "status": "converted"}) + "\n")
    return folder


def shared_data(*parts: str) -> Path:
    """A path inside ../shared/data, or a skip saying why when a user's clone has no such folder."""
    path = SHARED_DATA.joinpath(*parts)
    if not path.exists():
        pytest.skip(f"{path} is absent: the real STEP parts live beside the repository, not in it")
    return path


def needs_freecad() -> None:
    try:
        import FreeCAD  # noqa: F401
        import geouned  # noqa: F401
    except ImportError as e:
        pytest.skip(f"GEOUNED needs FreeCAD ({e}): run `make convert-env`")


PLATE = """# reuse: S6
import openmc
S1 = openmc.XPlane(x0=0.0)
S2 = openmc.XPlane(x0=10.0)
S3 = openmc.YPlane(y0=0.0)
S4 = openmc.YPlane(y0=10.0)
S5 = openmc.ZPlane(z0=0.0)
S6 = openmc.ZPlane(z0=5.0)
C1 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)
"""
"""A 10 x 10 x 5 plate to build on at its top face S6, as a script (the guard's and the checks' tests)."""
