"""Triangle meshes of cells, as GLB files and the web page take them (numpy only).

The meshes themselves are made from the cells' exact solids on the CAD kernel
(:mod:`csgpt.cad.tessellate`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["Mesh"]


@dataclass(frozen=True)
class Mesh:
    """Triangles with per-vertex normals (mm), outward and counter-clockwise seen from outside.

    Attributes:
        vertices: ``(n, 3)`` float32 positions.
        normals: ``(n, 3)`` float32 unit normals.
        triangles: ``(m, 3)`` uint32 vertex indices.
    """

    vertices: NDArray[np.float32]
    normals: NDArray[np.float32]
    triangles: NDArray[np.uint32]

    @property
    def volume(self) -> float:
        """The enclosed volume (divergence theorem over the triangles): a check of the mesh."""
        a, b, c = (self.vertices[self.triangles[:, k]].astype(float) for k in range(3))
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)
