"""Writing a corpus of synthetic parts: STEP files and a manifest, deterministic for a seed.

Part ``i`` of seed ``s`` depends on ``(s, i)`` alone: its random stream is
``numpy.random.default_rng([s, i])``, which picks a family by weight and draws parameters
until they pass the family's checks. The recipe is built with the CAD kernel (OCP, the
kernel under cadquery and build123d): boxes and cylinders fused and cut with its boolean
operations, checked (one valid solid of positive volume, every face an axis-aligned plane or
axis-parallel cylinder) and written as STEP with a fixed header, so the same ``n`` and seed
give the same bytes whatever the number of workers.

Every part gets one line in ``synth_manifest.jsonl``: written (file, family, parameters and the
draws refused on the way) or failed with its reason; no file is written for a failed part. A run
that is stopped and started again keeps the parts its manifest holds and makes the rest.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from csgpt.errors import CsgptError
from csgpt.synth.families import FAMILIES, Box, Cylinder, ImpossiblePart, Params, Recipe, check
from csgpt.synth.resumable import read_records, write_indexed

__all__ = ["MANIFEST", "SynthSummary", "draw_part", "part_name", "read_manifest", "synthesize", "write_part"]

MANIFEST = "synth_manifest.jsonl"
MAX_DRAWS = 100
"""Draws of parameters a part may refuse before it is recorded as failed."""
TIMESTAMP = "2000-01-01T00:00:00"
"""The time the STEP header records: fixed, so that files depend on their parameters alone."""


def part_name(index: int) -> str:
    """The file name of part ``index``."""
    return f"synth-{index:06d}.step"


def draw_part(seed: int, index: int) -> tuple[str, Params, list[str]]:
    """The family and checked parameters of part ``index``, and the first problem of each refused draw.

    Raises:
        ImpossiblePart: no draw in :data:`MAX_DRAWS` passed its checks.
    """
    rng = np.random.default_rng([seed, index])
    families = list(FAMILIES.values())
    weights = np.array([f.weight for f in families])
    family = families[int(rng.choice(len(families), p=weights / weights.sum()))]
    refused: list[str] = []
    for _ in range(MAX_DRAWS):
        params = family.sample(rng)
        try:
            check(family.name, params)
        except ImpossiblePart as e:
            refused.append(e.problems[0])
            continue
        return family.name, params, refused
    raise ImpossiblePart(family.name, params, [f"no draw in {MAX_DRAWS} passed the checks", *refused[:3]])


def _quiet() -> None:
    """Stop the kernel's translators from printing their statistics on standard output."""
    from OCP.Message import Message, Message_PrinterOStream

    Message.DefaultMessenger_s().RemovePrinters(Message_PrinterOStream.get_type_descriptor_s())


def _primitive(shape: Box | Cylinder) -> Any:
    """The kernel's solid for one box or cylinder."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCylinder
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt

    if isinstance(shape, Box):
        return BRepPrimAPI_MakeBox(gp_Pnt(*shape.lo), gp_Pnt(*shape.hi)).Shape()
    base = [0.0, 0.0, 0.0]
    first, second = (a for a in range(3) if a != shape.axis)
    base[first], base[second] = shape.center
    base[shape.axis] = shape.start
    direction = gp_Dir(*(1.0 if a == shape.axis else 0.0 for a in range(3)))
    return BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(*base), direction), shape.r, shape.end - shape.start).Shape()


def build_solid(recipe: Recipe) -> Any:
    """The recipe's solid: each step's primitives fused onto, or cut from, the part in one boolean operation.

    Raises:
        CsgptError: a boolean operation failed.
    """
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut, BRepAlgoAPI_Fuse
    from OCP.collections import List_TopoDS_Shape

    shape = None
    for step in recipe:
        tools = [_primitive(s) for s in step.shapes]
        if shape is None:
            shape, tools = tools[0], tools[1:]
        if not tools:
            continue
        operation = BRepAlgoAPI_Fuse() if step.add else BRepAlgoAPI_Cut()
        arguments, tool_list = List_TopoDS_Shape(), List_TopoDS_Shape()
        arguments.Append(shape)
        for tool in tools:
            tool_list.Append(tool)
        operation.SetArguments(arguments)
        operation.SetTools(tool_list)
        operation.Build()
        if not operation.IsDone():
            raise CsgptError(f"the CAD kernel could not {'fuse' if step.add else 'cut'} a step of the recipe")
        shape = operation.Shape()
    return shape


def _face_kinds(shape: Any) -> Counter[str]:
    """Kinds of the shape's faces, as :func:`csgpt.convert.step_file.read_step` counts them."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_SurfaceType
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    from csgpt.convert.step_file import ALIGNED

    def aligned(direction: Any) -> bool:
        return bool(max(abs(direction.X()), abs(direction.Y()), abs(direction.Z())) >= 1.0 - ALIGNED)

    kinds: Counter[str] = Counter()
    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        surface = BRepAdaptor_Surface(TopoDS.Face(explorer.Current()))
        kind = surface.GetType()
        if kind == GeomAbs_SurfaceType.GeomAbs_Plane and aligned(surface.Plane().Axis().Direction()):
            kinds["plane"] += 1
        elif kind == GeomAbs_SurfaceType.GeomAbs_Cylinder and aligned(surface.Cylinder().Axis().Direction()):
            kinds["cylinder"] += 1
        else:
            kinds[str(kind.name).removeprefix("GeomAbs_").lower()] += 1
        explorer.Next()
    return kinds


def solid_problems(shape: Any) -> list[str]:
    """Why a built shape is not one valid solid of axis-aligned planes and axis-parallel cylinders."""
    from OCP.BRepCheck import BRepCheck_Analyzer
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps
    from OCP.TopAbs import TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer

    problems = []
    solids, explorer = 0, TopExp_Explorer(shape, TopAbs_SOLID)
    while explorer.More():
        solids += 1
        explorer.Next()
    if solids != 1:
        problems.append(f"the part falls into {solids} solids")
    if not BRepCheck_Analyzer(shape).IsValid():
        problems.append("the kernel finds the solid invalid")
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    if not props.Mass() > 0:
        problems.append("the solid has no volume")
    other = [kind for kind in _face_kinds(shape) if kind not in ("plane", "cylinder")]
    if other:
        problems.append("faces that are not aligned planes or cylinders: " + ", ".join(sorted(other)))
    return problems


def write_step(shape: Any, path: Path, name: str) -> None:
    """Write one solid as STEP (mm) whose bytes depend on the shape and ``name`` alone.

    The plain STEP writer numbers products with a per-process counter and stamps the time in the
    header; a document with a named label and a fixed header time give neither.

    Raises:
        CsgptError: the kernel could not write the file.
    """
    from OCP.APIHeaderSection import APIHeaderSection_MakeHeader
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.Interface import Interface_Static
    from OCP.STEPCAFControl import STEPCAFControl_Writer
    from OCP.STEPControl import STEPControl_AsIs
    from OCP.TCollection import TCollection_ExtendedString, TCollection_HAsciiString
    from OCP.TDataStd import TDataStd_Name
    from OCP.TDocStd import TDocStd_Document
    from OCP.XCAFDoc import XCAFDoc_DocumentTool

    document = TDocStd_Document(TCollection_ExtendedString("XmlXCAF"))
    label = XCAFDoc_DocumentTool.ShapeTool_s(document.Main()).AddShape(shape, False)
    TDataStd_Name.Set_s(label, TCollection_ExtendedString(name))
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    writer = STEPCAFControl_Writer()
    for mode in (writer.SetColorMode, writer.SetLayerMode, writer.SetPropsMode):
        mode(False)
    writer.SetNameMode(True)
    writer.Transfer(document, STEPControl_AsIs)
    header = APIHeaderSection_MakeHeader(writer.ChangeWriter().Model())
    header.SetName(TCollection_HAsciiString(name))
    header.SetTimeStamp(TCollection_HAsciiString(TIMESTAMP))
    tmp = path.with_name(path.name + ".tmp")
    if writer.Write(str(tmp)) != IFSelect_RetDone:
        raise CsgptError(f"{path}: the CAD kernel could not write the STEP file")
    tmp.replace(path)  # atomic: a part file is whole or absent


def write_part(seed: int, index: int, out_dir: str | Path) -> dict[str, Any]:
    """Make part ``index`` of ``seed`` in ``out_dir``; returns its manifest record (never raises for a bad part)."""
    _quiet()
    name = part_name(index)
    record: dict[str, Any] = {"index": index, "seed": seed, "file": name, "status": "failed"}
    try:
        family, params, refused = draw_part(seed, index)
        record.update(family=family, params=params, refused=len(refused), refused_for=sorted(set(refused))[:5])
        shape = build_solid(check(family, params))
        problems = solid_problems(shape)
        if problems:
            record["reason"] = "; ".join(problems)
            return record
        write_step(shape, Path(out_dir) / name, Path(name).stem)
        record["status"] = "written"
    except CsgptError as e:
        record["reason"] = str(e)
    except Exception as e:  # a kernel failure costs this part only, and is recorded
        record["reason"] = f"{type(e).__name__}: {e}"
    return record


def read_manifest(out_dir: str | Path) -> list[dict[str, Any]]:
    """The manifest's records; a last line cut short by a kill is dropped (and cut from the file)."""
    return read_records(out_dir, MANIFEST)


@dataclass(frozen=True)
class SynthSummary:
    """What a run made.

    Attributes:
        written: parts written by this run.
        failed: parts this run could not make, by reason.
        kept: parts an earlier run had already made.
        families: parts written by this run, by family.
        refused: draws of parameters refused on the way (impossible combinations).
        seconds: wall time of the run.
    """

    written: int
    failed: dict[str, int]
    kept: int
    families: dict[str, int] = field(default_factory=dict)
    refused: int = 0
    seconds: float = 0.0


def synthesize(n: int, out_dir: str | Path, seed: int = 0, workers: int = 2, progress: bool = True) -> SynthSummary:
    """Write parts ``0 .. n-1`` of ``seed`` into ``out_dir`` with ``synth_manifest.jsonl``; resumes an earlier run.

    Raises:
        CsgptError: ``n`` or ``seed`` is negative, or ``out_dir`` holds parts of another seed.
    """
    start = time.perf_counter()
    run = write_indexed(
        n, out_dir, seed, manifest=MANIFEST, make=write_part, files=lambda r: [r["file"]],
        items="parts", unit="part", desc="synth", workers=workers, progress=progress,
    )  # fmt: skip
    written = [r for r in run.records if r["status"] == "written"]
    families = Counter(r["family"] for r in written)
    failed = Counter(r["reason"] for r in run.records if r["status"] != "written")
    refused = sum(r.get("refused", 0) for r in run.records)
    return SynthSummary(
        written=sum(families.values()),
        failed=dict(failed),
        kept=run.kept,
        families=dict(sorted(families.items())),
        refused=refused,
        seconds=time.perf_counter() - start,
    )
