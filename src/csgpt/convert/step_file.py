"""Reading a STEP file with the CAD kernel: its solids, its volume and the kinds of its faces.

The kernel converts the file's length unit to millimetres as it reads, so every number that
leaves this module is in mm.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from csgpt.errors import CsgptError

__all__ = ["SUPPORTED_FACES", "StepSolid", "read_step", "union_volume", "unsupported_faces", "unsupported_kinds"]

ALIGNED = 5e-7
"""How far from a coordinate axis a plane's normal or a cylinder's axis may point, as ``1 - |cos|``.

About 1e-3 rad: real parts have faces that a designer drew axis-aligned and that the CAD
export tilted by 1e-4 rad (ABC part 00001906). Such a part passes the filter; GEOUNED's planes
for those faces stay general planes, which the converter checks on the CAD kernel.
"""


@dataclass(frozen=True)
class StepSolid:
    """What the converter needs of a STEP file.

    Attributes:
        shape: the kernel's shape (all solids of the file).
        volume: total volume of the solids in mm^3.
        solids: how many solids the file holds.
        faces: face kinds, with ``plane``/``cylinder`` split into axis-aligned and ``tilted``.
        box: the solids' bounding box, (low corner, high corner), snapped to the script format's decimals.
    """

    shape: Any
    volume: float
    solids: int
    faces: Counter[str]
    box: tuple[list[float], list[float]]


def _axis_aligned(direction: Any) -> bool:
    largest: float = max(abs(direction.X()), abs(direction.Y()), abs(direction.Z()))
    return largest >= 1.0 - ALIGNED


def read_step(path: str | Path) -> StepSolid:
    """Read a STEP file.

    Raises:
        CsgptError: the file cannot be read, or holds no solid.
    """
    from OCP.Bnd import Bnd_Box
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.BRepBndLib import BRepBndLib
    from OCP.BRepGProp import BRepGProp
    from OCP.GeomAbs import GeomAbs_SurfaceType
    from OCP.GProp import GProp_GProps
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPControl import STEPControl_Reader
    from OCP.TopAbs import TopAbs_FACE, TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    reader = STEPControl_Reader()
    if not Path(path).is_file() or reader.ReadFile(str(path)) != IFSelect_RetDone:
        raise CsgptError(f"{path}: not a readable STEP file")
    reader.TransferRoots()
    shape = reader.OneShape()
    solids = 0
    explorer = TopExp_Explorer(shape, TopAbs_SOLID)
    while explorer.More():
        solids += 1
        explorer.Next()
    if solids == 0:
        raise CsgptError(f"{path}: the STEP file holds no solid")
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)

    faces: Counter[str] = Counter()
    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        surface = BRepAdaptor_Surface(TopoDS.Face(explorer.Current()))
        kind = surface.GetType()
        if kind == GeomAbs_SurfaceType.GeomAbs_Plane:
            faces["plane" if _axis_aligned(surface.Plane().Axis().Direction()) else "tilted plane"] += 1
        elif kind == GeomAbs_SurfaceType.GeomAbs_Cylinder:
            aligned = _axis_aligned(surface.Cylinder().Axis().Direction())
            faces["cylinder" if aligned else "tilted cylinder"] += 1
        else:
            faces[str(kind.name).removeprefix("GeomAbs_").lower()] += 1
        explorer.Next()
    bounds = Bnd_Box()
    BRepBndLib.AddOptimal_s(shape, bounds, False, False)
    low, high = bounds.CornerMin(), bounds.CornerMax()
    box = (
        [round(v, 6) + 0.0 for v in (low.X(), low.Y(), low.Z())],
        [round(v, 6) + 0.0 for v in (high.X(), high.Y(), high.Z())],
    )
    return StepSolid(shape, abs(props.Mass()), solids, faces, box)


SUPPORTED_FACES: dict[str, frozenset[str]] = {
    "aligned": frozenset({"plane", "cylinder"}),
    "planes": frozenset({"plane", "tilted plane", "cylinder"}),
}
"""The face kinds each surface filter keeps: ``aligned`` is the paper's (axis-aligned planes and
axis-parallel cylinders); ``planes`` also keeps tilted planes (chamfers, wedges)."""


def unsupported_faces(step: StepSolid, surfaces: str = "aligned") -> list[str]:
    """Face kinds that the surface filter ``surfaces`` does not keep, most common first (ties by name).

    Raises:
        ValueError: ``surfaces`` is not a filter of :data:`SUPPORTED_FACES`.
    """
    _check_filter(surfaces)
    return unsupported_kinds(step.faces, surfaces)


def _check_filter(surfaces: str) -> None:
    if surfaces not in SUPPORTED_FACES:
        raise ValueError(f"surfaces must be one of {', '.join(SUPPORTED_FACES)}, not {surfaces!r}")


def unsupported_kinds(faces: Mapping[str, int], surfaces: str = "aligned", kept: Iterable[str] = ()) -> list[str]:
    """The kinds of ``faces`` (counts by kind) that the surface filter ``surfaces`` does not keep,
    nor ``kept``, most common first (ties by name).

    Raises:
        ValueError: ``surfaces`` is not a filter of :data:`SUPPORTED_FACES`.
    """
    _check_filter(surfaces)
    keep = SUPPORTED_FACES[surfaces] | set(kept)
    return [kind for kind, _ in sorted(faces.items(), key=lambda kv: (-kv[1], kv[0])) if kind not in keep]


def union_volume(step: StepSolid) -> float:
    """The volume of the union of the file's solids: less than ``step.volume`` where solids overlap.

    Raises:
        GeometryError: the kernel failed to fuse the solids.
    """
    from OCP.TopAbs import TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer

    from csgpt.cad.solids import empty_shape, fuse, shape_volume

    union = empty_shape()
    explorer = TopExp_Explorer(step.shape, TopAbs_SOLID)
    while explorer.More():
        union = fuse(union, explorer.Current())
        explorer.Next()
    return abs(shape_volume(union))
