"""A STEP file's face kinds read from its text, so that a file the surface filter rejects costs
milliseconds, not the CAD kernel's read of it (on 60 KiCad models, with other work sharing the
two cores: 17 ms against 0.38 s, median; 39 ms against 1.0 s, mean).

A STEP file (ISO 10303-21) is a list of entity instances such as ``#12=PLANE('',#13);``. A face
(``ADVANCED_FACE``, ``FACE_SURFACE``) names its surface last; a plane, cylinder, cone, sphere or
torus names its placement (``AXIS2_PLACEMENT_3D``) first, and the placement its axis, a
``DIRECTION``. One pass of a regular expression finds every instance, and each face is given
the kind :func:`csgpt.convert.step_file.read_step` would give it: ``plane`` or ``tilted
plane``, ``cylinder`` or ``tilted cylinder`` (with the kernel's tolerance on the axis),
``cone``, ``sphere``, ``torus``, ``bsplinesurface``.

The text is trusted only where it is certain, and the kernel decides the rest:

- a face whose surface is of another entity type (a surface of revolution or of extrusion, an
  offset or trimmed surface: the kernel may read some of them as a cylinder or a plane) has no
  kind here;
- a plane's or a cylinder's axis is read where it lies in the file; a file that places its
  shapes with a rotation other than one taking axes to axes (``ITEM_DEFINED_TRANSFORMATION``,
  ``MAPPED_ITEM``, ``CARTESIAN_TRANSFORMATION_OPERATOR``) says nothing here of tilted faces;
- an axis within a factor of two of the kernel's tolerance is neither aligned nor tilted here.

A shape the file places twice has its faces counted once here (the kernel counts both copies).
"""

from __future__ import annotations

import math
import re
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from csgpt.convert.step_file import ALIGNED, unsupported_kinds

__all__ = ["StepText", "read_step_text", "scan_step"]

_PLACED = {  # surfaces that the kernel reads as the kind the file says, each with its placement first
    b"PLANE": "plane",
    b"CYLINDRICAL_SURFACE": "cylinder",
    b"CONICAL_SURFACE": "cone",
    b"SPHERICAL_SURFACE": "sphere",
    b"TOROIDAL_SURFACE": "torus",
}
_SPLINES = (b"B_SPLINE_SURFACE_WITH_KNOTS", b"B_SPLINE_SURFACE")
_FACES = (b"ADVANCED_FACE", b"FACE_SURFACE")
_AXES = (b"AXIS2_PLACEMENT_3D", b"DIRECTION")
_SOLIDS = (b"MANIFOLD_SOLID_BREP", b"BREP_WITH_VOIDS")
_TRANSFORMS = (b"ITEM_DEFINED_TRANSFORMATION", b"REPRESENTATION_MAP", b"MAPPED_ITEM")
_OPERATOR = b"CARTESIAN_TRANSFORMATION_OPERATOR"

_INSTANCES = re.compile(rb"#(\d+)\s*=\s*(" + b"|".join((*_FACES, *_PLACED, *_SPLINES, *_AXES)) + rb")\s*\(([^;]*);")
"""The instances of the types read here: number, type, arguments (cut at a ``;`` in a string,
which leaves that instance unread). Matching only these types keeps one pass over a 9 MB file
near 50 ms; a pattern for every instance, strings and all, takes seven times as long."""
_COMPLEX = re.compile(rb"#(\d+)\s*=\s*\(([^;]*);")
_TRANSFORM = re.compile(rb"(?:" + b"|".join(_TRANSFORMS) + rb")\s*\(([^;]*);")
_STRING = re.compile(rb"'[^']*'")
_REF = re.compile(rb"#(\d+)")
_NUMBER = rb"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
_DIRECTION = re.compile(rb"\(\s*" + rb"\s*,\s*".join([_NUMBER] * 3) + rb"\s*\)")

Vector = tuple[float, float, float]


@dataclass(frozen=True)
class StepText:
    """What a STEP file's text says of its faces.

    Attributes:
        faces: the faces by kind (the kinds of :func:`csgpt.convert.step_file.read_step`);
            ``unknown`` counts faces whose kind the text leaves to the kernel.
        solid: the file holds a solid (a ``MANIFOLD_SOLID_BREP`` or ``BREP_WITH_VOIDS``).
        oriented: the file places its shapes, if at all, by rotations that take axes to axes, so
            that an axis in the file is aligned or tilted as it lies.
    """

    faces: Counter[str]
    solid: bool
    oriented: bool

    def unsupported(self, surfaces: str = "aligned") -> list[str]:
        """The face kinds that the surface filter ``surfaces`` does not keep and that the text
        proves, most common first (ties by name), as
        :func:`csgpt.convert.step_file.unsupported_faces` names them; empty where the text proves
        none, or where the file holds no solid (the kernel decides then).

        Raises:
            ValueError: ``surfaces`` is not a filter of :data:`csgpt.convert.step_file.SUPPORTED_FACES`.
        """
        kinds = unsupported_kinds(self.faces, surfaces, kept=("unknown",))
        return kinds if self.solid else []


def _tilt(direction: Vector | None) -> bool | None:
    """Whether an axis is tilted (None: too near the kernel's tolerance to tell, or unreadable)."""
    if direction is None:
        return None
    norm = math.sqrt(sum(v * v for v in direction))
    if not norm > 0:
        return None
    off = 1.0 - max(abs(v) for v in direction) / norm
    if off < ALIGNED / 2:
        return False
    if off > ALIGNED * 2:
        return True
    return None


class _Instances:
    """The instances of one file that this module reads, by number."""

    def __init__(self, data: bytes) -> None:
        self.types: dict[bytes, bytes] = {}
        self.args: dict[bytes, bytes] = {}
        self.faces: list[bytes] = []  # each face's surface (b"" where unreadable)
        for number, kind, arguments in _INSTANCES.findall(data):
            if kind in _FACES:
                refs = _REF.findall(_STRING.sub(b"''", arguments))
                self.faces.append(refs[-1] if refs else b"")
            else:
                self.types[number], self.args[number] = kind, arguments

    def direction(self, ref: bytes | None, default: Vector) -> Vector | None:
        if ref is None:
            return default
        found = _DIRECTION.search(self.args[ref]) if self.types.get(ref) == b"DIRECTION" else None
        return (float(found[1]), float(found[2]), float(found[3])) if found else None

    def axes(self, placement: bytes) -> tuple[Vector | None, Vector | None]:
        """A placement's axis and reference direction (None where unreadable)."""
        if self.types.get(placement) != b"AXIS2_PLACEMENT_3D":
            return None, None
        fields = [f.strip() for f in _STRING.sub(b"''", self.args[placement]).rstrip(b") \t\r\n").split(b",")]
        if len(fields) != 4 or any(not (f == b"$" or _REF.fullmatch(f)) for f in fields[2:]):
            return None, None
        axis, ref_direction = (f[1:] if f != b"$" else None for f in fields[2:])
        return self.direction(axis, (0.0, 0.0, 1.0)), self.direction(ref_direction, (1.0, 0.0, 0.0))

    def placement(self, surface: bytes) -> bytes:
        found = _REF.search(_STRING.sub(b"''", self.args[surface]))
        return found[1] if found else b""


def _oriented(data: bytes, instances: _Instances) -> bool:
    """Whether every placement of a shape in the file takes axes to axes (see the module's docstring)."""
    if _OPERATOR in data:
        return False
    if not any(t in data for t in _TRANSFORMS):
        return True
    for arguments in _TRANSFORM.findall(data):
        for ref in _REF.findall(_STRING.sub(b"''", arguments)):
            if instances.types.get(ref) == b"AXIS2_PLACEMENT_3D" and not all(
                _tilt(a) is False for a in instances.axes(ref)
            ):
                return False
    return True


def read_step_text(data: bytes) -> StepText | None:
    """The faces of a STEP file's text by kind; None where the text is not ISO 10303-21."""
    if data.lstrip()[:13] != b"ISO-10303-21;":
        return None
    instances = _Instances(data)
    oriented = _oriented(data, instances)
    complex_args: dict[bytes, bytes] | None = None
    faces: Counter[str] = Counter()
    for ref in instances.faces:
        kind = instances.types.get(ref)
        name = _PLACED.get(kind) if kind else None
        if name in ("plane", "cylinder"):
            tilted = _tilt(instances.axes(instances.placement(ref))[0]) if oriented else None
            name = None if tilted is None else f"tilted {name}" if tilted else name
        elif kind in _SPLINES:
            name = "bsplinesurface"
        elif kind is None and ref:  # a complex instance, as a rational B-spline surface is written
            if complex_args is None:
                complex_args = dict(_COMPLEX.findall(data))
            if any(s + b"(" in complex_args.get(ref, b"").replace(b" ", b"") for s in _SPLINES):
                name = "bsplinesurface"
        faces[name or "unknown"] += 1
    return StepText(faces, any(s in data for s in _SOLIDS), oriented)


def scan_step(path: str | Path) -> StepText | None:
    """What a STEP file's text says of its faces; None where it cannot be read or is no ISO 10303-21 text."""
    try:
        data = Path(path).read_bytes()
    except OSError:
        return None
    return read_step_text(data)
