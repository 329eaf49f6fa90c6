"""Triangle meshes of cells, from their exact solids on the CAD kernel (the ``cad`` extra).

Each cell's solid (:func:`csgpt.cad.solids.cell_solid`, all cut at one world box) is meshed by
the kernel's ``BRepMesh`` within a chord deviation; the mesh keeps the kernel's normals, so round
faces shade smoothly in a viewer. Used for GLB and STL files (:mod:`csgpt.render.glb`,
:mod:`csgpt.cad.export`) and the web page, not for the pictures, which cast rays through the
exact cells instead.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from csgpt.csg.aligned import bounding_box
from csgpt.csg.cells import Cell
from csgpt.errors import CsgptError
from csgpt.render.mesh import Mesh

__all__ = ["ANGULAR_DEFLECTION", "cell_meshes", "default_tolerance", "shape_mesh"]

ANGULAR_DEFLECTION = 0.2
"""Largest angle between the normals of neighbouring triangles on a round face (radians)."""


def default_tolerance(cells: Sequence[Cell]) -> float:
    """A chord deviation of 0.05% of the part's bounding-box diagonal, at least 0.001 mm."""
    lo, hi = bounding_box(cells)
    return max(1e-3, 5e-4 * math.dist(lo, hi))


def shape_mesh(shape: object, tolerance: float, angle: float = ANGULAR_DEFLECTION) -> Mesh:
    """Mesh a kernel shape: every face's triangles, turned the way the face is oriented.

    Raises:
        CsgptError: the kernel left a face without triangles.
    """
    from OCP.BRep import BRep_Tool
    from OCP.BRepLib import BRepLib_ToolTriangulatedShape
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopLoc import TopLoc_Location
    from OCP.TopoDS import TopoDS

    BRepMesh_IncrementalMesh(shape, tolerance, False, angle, True)
    vertices: list[NDArray[np.float64]] = []
    normals: list[NDArray[np.float64]] = []
    triangles: list[NDArray[np.int64]] = []
    offset = 0
    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        face = TopoDS.Face(explorer.Current())
        explorer.Next()
        location = TopLoc_Location()
        mesh = BRep_Tool.Triangulation_s(face, location)
        if mesh is None:
            raise CsgptError("the CAD kernel left a face without triangles")
        if not mesh.HasNormals():
            BRepLib_ToolTriangulatedShape.ComputeNormals_s(face, mesh)
        transform = location.Transformation()
        points, directions = [], []
        for i in range(1, mesh.NbNodes() + 1):
            p = mesh.Node(i).Transformed(transform)
            d = mesh.Normal(i).Transformed(transform)
            points.append((p.X(), p.Y(), p.Z()))
            directions.append((d.X(), d.Y(), d.Z()))
        corners = np.array([mesh.Triangle(i).Get() for i in range(1, mesh.NbTriangles() + 1)], dtype=np.int64) - 1
        n = np.array(directions, dtype=float).reshape(-1, 3)
        if face.Orientation() == TopAbs_REVERSED:
            corners = corners[:, ::-1]
            n = -n
        vertices.append(np.array(points, dtype=float).reshape(-1, 3))
        normals.append(n)
        triangles.append(corners.reshape(-1, 3) + offset)
        offset += len(points)
    if not vertices:
        return Mesh(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint32))
    return Mesh(
        np.concatenate(vertices).astype(np.float32),
        np.concatenate(normals).astype(np.float32),
        np.concatenate(triangles).astype(np.uint32),
    )


def cell_meshes(cells: Sequence[Cell], tolerance: float | None = None) -> list[Mesh]:
    """One mesh per cell (an empty mesh for an empty cell), all cut at one world box.

    Raises:
        UnsupportedSurfaceError: a cell has a general (tilted) cylinder.
        GeometryError: the kernel failed a boolean operation.
    """
    from csgpt.cad.solids import cell_solid, world_box

    world = world_box(cells)
    chord = default_tolerance(cells) if tolerance is None else tolerance
    return [shape_mesh(cell_solid(c, world), chord) for c in cells]
