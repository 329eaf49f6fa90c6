"""Binary glTF 2.0 (GLB): one mesh per cell, each with its own colour (numpy and the standard library).

glTF counts in metres with ``y`` up; the parts count in millimetres with ``z`` up. The meshes keep
their millimetre coordinates and a root node scales them by 0.001 and turns ``z`` up into ``y``
up, so a viewer shows the part the right size and the right way up.
"""

from __future__ import annotations

import json
import math
import struct
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from csgpt.render.mesh import Mesh

__all__ = ["encode_glb", "write_glb"]

_FLOAT, _UINT = 5126, 5125
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_Z_UP_TO_Y_UP = [-math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)]  # -90 degrees about x, as (x, y, z, w)


def _linear(channel: float) -> float:
    """An sRGB channel in 0..1 as the linear value glTF's base colour expects."""
    return channel / 12.92 if channel <= 0.04045 else ((channel + 0.055) / 1.055) ** 2.4


def encode_glb(meshes: Sequence[Mesh], colors: Sequence[tuple[float, float, float]], names: Sequence[str]) -> bytes:
    """The GLB file of the meshes, mesh ``k`` named ``names[k]`` and coloured ``colors[k]`` (sRGB, 0..1).

    Empty meshes are left out (a glTF mesh must have triangles).

    Raises:
        ValueError: the three sequences differ in length.
    """
    if not len(meshes) == len(colors) == len(names):
        raise ValueError(f"{len(meshes)} meshes, {len(colors)} colours and {len(names)} names")
    blob = bytearray()
    views: list[dict[str, int]] = []
    accessors: list[dict[str, object]] = []
    gltf_meshes: list[dict[str, object]] = []
    materials: list[dict[str, object]] = []
    nodes: list[dict[str, object]] = [{"name": "part", "scale": [0.001] * 3, "rotation": _Z_UP_TO_Y_UP, "children": []}]

    def add(data: bytes, target: int) -> int:
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
        blob.extend(data)
        blob.extend(b"\0" * (-len(blob) % 4))
        return len(views) - 1

    for mesh, color, name in zip(meshes, colors, names):
        if len(mesh.triangles) == 0:
            continue
        position = len(accessors)
        accessors.append(
            {
                "bufferView": add(np.ascontiguousarray(mesh.vertices, "<f4").tobytes(), _ARRAY_BUFFER),
                "componentType": _FLOAT,
                "count": len(mesh.vertices),
                "type": "VEC3",
                "min": [float(x) for x in mesh.vertices.min(axis=0)],
                "max": [float(x) for x in mesh.vertices.max(axis=0)],
            }
        )
        accessors.append(
            {
                "bufferView": add(np.ascontiguousarray(mesh.normals, "<f4").tobytes(), _ARRAY_BUFFER),
                "componentType": _FLOAT,
                "count": len(mesh.normals),
                "type": "VEC3",
            }
        )
        accessors.append(
            {
                "bufferView": add(np.ascontiguousarray(mesh.triangles, "<u4").tobytes(), _ELEMENT_ARRAY_BUFFER),
                "componentType": _UINT,
                "count": int(mesh.triangles.size),
                "type": "SCALAR",
            }
        )
        materials.append(
            {
                "name": name,
                "pbrMetallicRoughness": {
                    "baseColorFactor": [*(_linear(c) for c in color), 1.0],
                    "metallicFactor": 0.0,
                    "roughnessFactor": 0.7,
                },
            }
        )
        primitive = {
            "attributes": {"POSITION": position, "NORMAL": position + 1},
            "indices": position + 2,
            "material": len(materials) - 1,
        }
        gltf_meshes.append({"name": name, "primitives": [primitive]})
        nodes.append({"name": name, "mesh": len(gltf_meshes) - 1})
        children = nodes[0]["children"]
        assert isinstance(children, list)
        children.append(len(nodes) - 1)

    document: dict[str, object] = {
        "asset": {"version": "2.0", "generator": "csgpt"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
    }
    if gltf_meshes:
        document |= {
            "meshes": gltf_meshes,
            "materials": materials,
            "accessors": accessors,
            "bufferViews": views,
            "buffers": [{"byteLength": len(blob)}],
        }
    text = json.dumps(document, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    chunks = struct.pack("<I4s", len(text), b"JSON") + text
    if blob:
        chunks += struct.pack("<I4s", len(blob), b"BIN\0") + bytes(blob)
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


def write_glb(
    meshes: Sequence[Mesh], colors: Sequence[tuple[float, float, float]], names: Sequence[str], path: str | Path
) -> Path:
    """Write :func:`encode_glb` to a file (atomically)."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    tmp.write_bytes(encode_glb(meshes, colors, names))
    tmp.replace(out)
    return out
