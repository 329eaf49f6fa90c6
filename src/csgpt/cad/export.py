"""Writing parts as CAD files: STEP (exact solids), STL (triangles) and GLB (coloured cells).

:func:`export_part` is what ``csgpt export`` runs: it picks the format by the file's suffix,
refuses cells that have no finite solid, writes the file, and measures it again: a STEP file is
read back with the kernel and its volume compared with the cells' exact volume
(:func:`csgpt.csg.cell_volume`); a mesh is compared the same way, within its chord tolerance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from csgpt.cad.solids import part_solid, shape_volume
from csgpt.cad.tessellate import ANGULAR_DEFLECTION, cell_meshes, default_tolerance
from csgpt.csg import tolerances
from csgpt.csg.cells import Cell
from csgpt.csg.volume import cell_volume
from csgpt.errors import CsgptError, GeometryError
from csgpt.render.glb import write_glb as write_meshes
from csgpt.render.mesh import Mesh
from csgpt.render.views import INPUT_COLOR, OUTPUT_COLORS

__all__ = [
    "FORMATS",
    "MESH_VOLUME_TOLERANCE",
    "STEP_VOLUME_TOLERANCE",
    "ExportReport",
    "export_part",
    "read_step",
    "write_glb",
    "write_step",
    "write_stl",
]

FORMATS = {".step": "step", ".stp": "step", ".stl": "stl", ".glb": "glb"}
"""File suffixes and the formats they pick."""

STEP_VOLUME_TOLERANCE = 1e-6
"""Largest relative difference between a STEP file's volume, read back, and the cells' volume."""

MESH_VOLUME_TOLERANCE = 1e-2
"""The same for a mesh: its polygons cut round faces short, by up to 0.7% of a circle's area at
the angular deflection the meshes are made with (:data:`csgpt.cad.tessellate.ANGULAR_DEFLECTION`)."""


def _quiet() -> None:
    """Stop the kernel's translators from printing their statistics on standard output."""
    from OCP.Message import Message, Message_PrinterOStream

    messenger = Message.DefaultMessenger_s()
    messenger.RemovePrinters(Message_PrinterOStream.get_type_descriptor_s())


def _temporary(out: Path) -> Path:
    out.parent.mkdir(parents=True, exist_ok=True)
    return out.with_name(f".{out.name}.tmp")


def write_step(cells: Sequence[Cell], path: str | Path) -> Path:
    """Write the union of the cells as one exact solid in a STEP file (mm).

    Raises:
        CsgptError: the kernel could not build or write the solid.
    """
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.Interface import Interface_Static
    from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer

    _quiet()
    shape = part_solid(cells)
    writer = STEPControl_Writer()
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    writer.Transfer(shape, STEPControl_AsIs)
    out = Path(path)
    tmp = _temporary(out)
    if writer.Write(str(tmp)) != IFSelect_RetDone:
        raise CsgptError(f"{out}: the CAD kernel could not write the STEP file")
    tmp.replace(out)
    return out


def read_step(path: str | Path) -> object:
    """The shape in a STEP file, in mm.

    Raises:
        CsgptError: the file cannot be read as STEP.
    """
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPControl import STEPControl_Reader

    _quiet()
    reader = STEPControl_Reader()
    if reader.ReadFile(str(path)) != IFSelect_RetDone or reader.TransferRoots() == 0:
        raise CsgptError(f"{path}: the CAD kernel cannot read this STEP file")
    return reader.OneShape()


def write_stl(cells: Sequence[Cell], path: str | Path, tolerance: float = 0.05) -> Path:
    """Write the union of the cells as a triangle mesh (binary STL), within ``tolerance`` mm."""
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.StlAPI import StlAPI_Writer

    shape = part_solid(cells)
    BRepMesh_IncrementalMesh(shape, tolerance, False, ANGULAR_DEFLECTION, True)
    out = Path(path)
    tmp = _temporary(out)
    writer = StlAPI_Writer()
    writer.ASCIIMode = False
    if not writer.Write(shape, str(tmp)):
        raise CsgptError(f"{out}: the CAD kernel could not write the STL file")
    tmp.replace(out)
    return out


def write_glb(
    cells: Sequence[Cell],
    path: str | Path,
    colors: Sequence[tuple[float, float, float]] | None = None,
    names: Sequence[str] | None = None,
    tolerance: float | None = None,
) -> Path:
    """Write each cell as a mesh of its own, in its own colour, in a binary glTF file.

    Args:
        cells: the cells.
        path: the file to write.
        colors: sRGB colour of each cell (default: the pictures' output colour for all).
        names: name of each cell's mesh (default ``C1``, ``C2``, ...).
        tolerance: chord deviation of the meshes in mm (default: 0.05% of the part's diagonal).

    Raises:
        UnsupportedSurfaceError: a cell has a general (tilted) cylinder.
        GeometryError: the kernel failed a boolean operation.
    """
    _glb(cells, Path(path), colors, names, tolerance)
    return Path(path)


def _glb(
    cells: Sequence[Cell],
    path: Path,
    colors: Sequence[tuple[float, float, float]] | None,
    names: Sequence[str] | None,
    tolerance: float | None,
) -> list[Mesh]:
    meshes = cell_meshes(cells, tolerance)
    colors = [OUTPUT_COLORS[0]] * len(cells) if colors is None else colors
    names = [f"C{i + 1}" for i in range(len(cells))] if names is None else names
    write_meshes(meshes, colors, names, path)
    return meshes


@dataclass(frozen=True)
class ExportReport:
    """What :func:`export_part` wrote, and how well the file's volume matches the cells'.

    Attributes:
        path: the file written.
        format: ``step``, ``stl`` or ``glb``.
        cells: how many cells it holds.
        volume: the cells' exact volume (mm^3).
        file_volume: the volume of what the file holds, measured again (mm^3).
        tolerance: the relative difference allowed: :data:`STEP_VOLUME_TOLERANCE` for STEP,
            :data:`MESH_VOLUME_TOLERANCE` for meshes.
    """

    path: Path
    format: str
    cells: int
    volume: float
    file_volume: float
    tolerance: float

    @property
    def relative_error(self) -> float:
        return abs(self.file_volume - self.volume) / max(self.volume, tolerances.VOLUME)

    @property
    def ok(self) -> bool:
        return self.relative_error <= self.tolerance


def _checked_volume(cells: Sequence[Cell], first_name: int) -> float:
    """The cells' total exact volume.

    Raises:
        GeometryError: a cell is unbounded, or every cell is empty.
    """
    total = 0.0
    for i, cell in enumerate(cells):
        volume = cell_volume(cell)
        if math.isinf(volume):
            raise GeometryError(f"cell C{first_name + i} is unbounded: it has no finite solid to export")
        total += volume
    if total <= tolerances.VOLUME:
        raise GeometryError("the cells are empty: there is nothing to export")
    return total


def export_part(
    input_cells: Sequence[Cell],
    output_cells: Sequence[Cell] = (),
    path: str | Path = "part.step",
    *,
    only_output: bool = False,
) -> ExportReport:
    """Write a part (input cells, then output cells) as STEP, STL or GLB, picked by the suffix.

    In a GLB file input cells are grey and output cells in colour, as in the pictures; STEP and
    STL hold the union. With ``only_output`` the file holds the output cells alone.

    Raises:
        CsgptError: an unknown suffix, or nothing to write.
        GeometryError: a cell is unbounded, or the kernel failed to build the solids.
        UnsupportedSurfaceError: a cell has a general (tilted) cylinder.
    """
    out = Path(path)
    kind = FORMATS.get(out.suffix.lower())
    if kind is None:
        raise CsgptError(f"{out}: unknown format {out.suffix!r}; use one of {', '.join(FORMATS)}")
    if only_output and not output_cells:
        raise CsgptError("only the output was asked for, but the part has no output cells")
    first = len(input_cells) + 1 if only_output else 1
    cells = tuple(output_cells) if only_output else (*input_cells, *output_cells)
    volume = _checked_volume(cells, first)
    if kind == "step":
        write_step(cells, out)
        return ExportReport(out, kind, len(cells), volume, shape_volume(read_step(out)), STEP_VOLUME_TOLERANCE)

    chord = default_tolerance(cells)
    if kind == "stl":
        write_stl(cells, out, chord)
        file_volume = _stl_volume(out)
    else:
        grey = 0 if only_output else len(input_cells)
        colors = [INPUT_COLOR] * grey + [OUTPUT_COLORS[0]] * (len(cells) - grey)
        meshes = _glb(cells, out, colors, [f"C{first + i}" for i in range(len(cells))], chord)
        file_volume = sum(m.volume for m in meshes)
    return ExportReport(out, kind, len(cells), volume, file_volume, MESH_VOLUME_TOLERANCE)


def _stl_volume(path: Path) -> float:
    """The volume a binary STL file encloses (divergence theorem over its triangles)."""
    import numpy as np

    data = path.read_bytes()
    count = int.from_bytes(data[80:84], "little")
    records = np.frombuffer(
        data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]), count=count, offset=84
    )
    v = records["v"].astype(float)
    return float(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum() / 6.0)
