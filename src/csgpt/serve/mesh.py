"""Meshes for the page: each cell's triangles, and for each triangle the surface it lies on.

Every cell's exact solid (:func:`csgpt.cad.solids.cell_solid`, all cut at one world box) is
meshed face by face on the CAD kernel. Each face of the solid lies on one surface of the cell:
the surface that the face's triangle centres lie closest to, all of them within the chord
deviation (the centre of a triangle on a plane lies on the plane; on a cylinder, inside it by
less than the chord deviation, and away from the planes that cap it). So a click on a triangle
names a surface of the script, ``S6``, the way the script names it.

The page gets the meshes as JSON with the arrays in base64 (little-endian float32 positions and
normals, uint32 corner indices, uint16 surface indices per triangle into the ``surfaces`` table;
65535 where no surface fits).
"""

from __future__ import annotations

import base64
import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from csgpt.cad.tessellate import ANGULAR_DEFLECTION, default_tolerance, shape_mesh
from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import AxisCylinder, AxisPlane, Cylinder, Plane, Surface, parameters
from csgpt.errors import CsgptError
from csgpt.script import format_number

__all__ = [
    "KERNEL_LOCK",
    "NO_SURFACE",
    "CellMesh",
    "cell_face_meshes",
    "cell_meshes",
    "mesh_payload",
    "surface_distance",
    "surface_label",
]

NO_SURFACE = 0xFFFF
"""The surface index of a triangle that lies on none of its cell's surfaces."""

KERNEL_LOCK = threading.Lock()
"""Held around the server's work on the CAD kernel, so that two threads never drive it at once."""


def surface_label(name: str, surface: Surface) -> str:
    """``S6 ZPlane z0=10.0``: a surface as the page lists it."""
    args = " ".join(f"{k}={format_number(v)}" for k, v in parameters(surface).items())
    return f"{name} {type(surface).__name__} {args}"


def surface_distance(surface: Surface, points: NDArray[np.float64]) -> NDArray[np.float64]:
    """The distance of each point from the surface (mm)."""
    p = np.asarray(points, dtype=float)
    if isinstance(surface, AxisPlane):
        distance: NDArray[np.float64] = np.abs(p[..., surface.axis] - surface.offset)
        return distance
    if isinstance(surface, (AxisCylinder, Cylinder)):
        squared = np.maximum(surface.evaluate(p) + surface.r**2, 0.0)
        return np.abs(np.sqrt(squared) - surface.r)
    if isinstance(surface, Plane):
        return np.abs(surface.evaluate(p)) / float(np.linalg.norm([surface.a, surface.b, surface.c]))
    raise TypeError(f"not a surface: {surface!r}")


@dataclass(frozen=True)
class CellMesh:
    """One cell's triangles and the surface of each.

    Attributes:
        name: the cell's name in the script (``C2``).
        role: ``input`` or ``output``.
        vertices: ``(n, 3)`` float32 positions (mm).
        normals: ``(n, 3)`` float32 unit normals.
        triangles: ``(m, 3)`` uint32 corner indices.
        surfaces: ``(m,)`` the surface each triangle lies on, or ``None`` where none fits.
    """

    name: str
    role: str
    vertices: NDArray[np.float32]
    normals: NDArray[np.float32]
    triangles: NDArray[np.uint32]
    surfaces: tuple[Surface | None, ...]


def _faces(shape: object) -> list[object]:
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer

    faces = []
    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        faces.append(explorer.Current())
        explorer.Next()
    return faces


def cell_face_meshes(cells: Sequence[Cell], tolerance: float | None = None) -> list[list[tuple[Surface | None, Any]]]:
    """For each cell, its faces as ``(surface, mesh)``; the caller holds :data:`KERNEL_LOCK`.

    Raises:
        UnsupportedSurfaceError: a cell has a general cylinder.
        GeometryError: the kernel failed a boolean operation.
    """
    from OCP.BRepMesh import BRepMesh_IncrementalMesh

    from csgpt.cad.solids import cell_solid, world_box

    world = world_box(cells)
    chord = default_tolerance(cells) if tolerance is None else tolerance
    allowed = 2.0 * chord + 1e-6
    out = []
    for cell in cells:
        solid = cell_solid(cell, world)
        BRepMesh_IncrementalMesh(solid, chord, False, ANGULAR_DEFLECTION, True)
        faces = []
        for face in _faces(solid):
            mesh = shape_mesh(face, chord)
            if len(mesh.triangles) == 0:
                continue
            centres = mesh.vertices[mesh.triangles].astype(float).mean(axis=1)
            worst = [float(surface_distance(s, centres).max()) for s in cell.surfaces]
            best = int(np.argmin(worst))
            faces.append((cell.surfaces[best] if worst[best] <= allowed else None, mesh))
        out.append(faces)
    return out


def cell_meshes(cells: Sequence[Cell], names: Sequence[str], roles: Sequence[str]) -> list[CellMesh]:
    """Each cell as one mesh with a surface per triangle (takes :data:`KERNEL_LOCK`).

    Raises:
        CsgptError: the kernel could not build or mesh a cell.
    """
    with KERNEL_LOCK:
        per_cell = cell_face_meshes(cells)
    out = []
    for name, role, faces in zip(names, roles, per_cell):
        vertices = [np.zeros((0, 3), np.float32)]
        normals = [np.zeros((0, 3), np.float32)]
        triangles = [np.zeros((0, 3), np.uint32)]
        surfaces: list[Surface | None] = []
        offset = 0
        for surface, mesh in faces:
            vertices.append(mesh.vertices)
            normals.append(mesh.normals)
            triangles.append(mesh.triangles + np.uint32(offset))
            surfaces += [surface] * len(mesh.triangles)
            offset += len(mesh.vertices)
        out.append(
            CellMesh(
                name,
                role,
                np.concatenate(vertices).astype(np.float32),
                np.concatenate(normals).astype(np.float32),
                np.concatenate(triangles).astype(np.uint32),
                tuple(surfaces),
            )
        )
    return out


def _b64(array: NDArray[Any], dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode("ascii")


def mesh_payload(
    cells: Sequence[Cell], names: Mapping[str, Surface], inputs: int, colors: Sequence[tuple[float, float, float]]
) -> dict[str, Any]:
    """The JSON the page draws: the surfaces in scope and one mesh per cell.

    Args:
        cells: every cell, the input's first.
        names: every surface name in scope (``Script.names``), in the script's order.
        inputs: how many of the cells are the input (the rest are output).
        colors: the sRGB colour (0..1) of each cell.

    Raises:
        CsgptError: the kernel could not build or mesh a cell.
    """
    if len(colors) != len(cells):
        raise ValueError(f"{len(cells)} cells but {len(colors)} colours")
    table = list(names)
    index: dict[Surface, int] = {}
    for i, surface in enumerate(names.values()):
        index.setdefault(surface, i)  # two names of one surface: the first names it
    roles = ["input" if i < inputs else "output" for i in range(len(cells))]
    meshes = cell_meshes(cells, [f"C{i + 1}" for i in range(len(cells))], roles)
    used: set[int] = set()
    out_cells = []
    for mesh, color in zip(meshes, colors):
        ids = np.array([NO_SURFACE if s is None else index.get(s, NO_SURFACE) for s in mesh.surfaces], np.uint16)
        used.update(int(i) for i in np.unique(ids) if i != NO_SURFACE)
        out_cells.append(
            {
                "name": mesh.name,
                "role": mesh.role,
                "color": list(color),
                "triangles": len(mesh.triangles),
                "positions": _b64(mesh.vertices, "<f4"),
                "normals": _b64(mesh.normals, "<f4"),
                "indices": _b64(mesh.triangles, "<u4"),
                "surfaces": _b64(ids, "<u2"),
            }
        )
    if not any(m.triangles.size for m in meshes):
        raise CsgptError("the part has no volume to show: every cell is empty")
    everything = np.concatenate([m.vertices for m in meshes if len(m.vertices)])
    return {
        "surfaces": [
            {"name": n, "kind": type(names[n]).__name__, "label": surface_label(n, names[n]), "shown": i in used}
            for i, n in enumerate(table)
        ],
        "cells": out_cells,
        "box": [everything.min(axis=0).tolist(), everything.max(axis=0).tolist()],
    }
