"""Writing parts as CAD files: STEP (exact solids) and STL (triangles)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from csgpt.cad.solids import part_solid
from csgpt.csg.cells import Cell
from csgpt.errors import CsgptError

__all__ = ["write_step", "write_stl"]


def _quiet() -> None:
    """Stop the kernel's translators from printing their statistics on standard output."""
    from OCP.Message import Message, Message_PrinterOStream

    messenger = Message.DefaultMessenger_s()
    messenger.RemovePrinters(Message_PrinterOStream.get_type_descriptor_s())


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
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    if writer.Write(str(tmp)) != IFSelect_RetDone:
        raise CsgptError(f"{out}: the CAD kernel could not write the STEP file")
    tmp.replace(out)
    return out


def write_stl(cells: Sequence[Cell], path: str | Path, tolerance: float = 0.05) -> Path:
    """Write the union of the cells as a triangle mesh (binary STL), within ``tolerance`` mm."""
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.StlAPI import StlAPI_Writer

    shape = part_solid(cells)
    BRepMesh_IncrementalMesh(shape, tolerance, False, 0.3, True)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    writer = StlAPI_Writer()
    writer.ASCIIMode = False
    if not writer.Write(shape, str(out)):
        raise CsgptError(f"{out}: the CAD kernel could not write the STL file")
    return out
