"""Cells as exact solids of the CAD kernel (OCP), by boolean operations on boxes and cylinders.

A cell's plane half-spaces make a box; the sides that no plane bounds are cut at a *world box*
that lies well beyond every surface of the cell (:func:`world_box`), so a solid that reaches the
world box is unbounded (:func:`reaches_world`). The box is then intersected with each cylinder
the cell lies inside and has each cylinder it lies outside of cut away.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Sequence

from csgpt.csg.aligned import align, plane_bounds
from csgpt.csg.cells import Cell, Part
from csgpt.csg.surfaces import AxisCylinder, AxisPlane, Plane, other_axes
from csgpt.errors import GeometryError, UnsupportedSurfaceError

try:
    from OCP.Bnd import Bnd_Box
    from OCP.BRep import BRep_Builder
    from OCP.BRepAlgoAPI import BRepAlgoAPI_BooleanOperation, BRepAlgoAPI_Common, BRepAlgoAPI_Cut, BRepAlgoAPI_Fuse
    from OCP.BRepBndLib import BRepBndLib
    from OCP.BRepGProp import BRepGProp
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCylinder
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt
    from OCP.GProp import GProp_GProps
    from OCP.ShapeAnalysis import ShapeAnalysis_ShapeTolerance
    from OCP.TopAbs import TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS_Compound, TopoDS_Shape
except ImportError as error:  # pragma: no cover - depends on the environment
    raise ImportError("csgpt.cad needs the CAD kernel OCP: pip install 'csgpt[cad]'") from error

__all__ = [
    "SEAM_ANGLE",
    "WORLD_MARGIN",
    "World",
    "cell_solid",
    "common",
    "cut",
    "empty_shape",
    "fuse",
    "is_void",
    "part_solid",
    "plane_box",
    "reaches_world",
    "shape_area",
    "shape_tolerance",
    "shape_volume",
    "world_box",
]

World = tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
"""A box as closed intervals on x, y and z."""

WORLD_MARGIN = 10.0
"""How far the world box lies beyond every surface coordinate of the cells it is made for (mm).

Anything well over the 1 mm that :func:`reaches_world` allows will do; a small box keeps the
faces of unbounded solids small, and so the areas subtracted from one another accurate.
"""

SEAM_ANGLE = 1.0
"""Where a cylinder's seam lies by default, in radians from the first of its other axes.

No tangency point of integer (or rational) geometry lies at this angle; OCCT's booleans can drop
a pair of tangent faces when the tangency falls on a seam.
"""

INTEGRATION_EPS = 1e-9
"""Relative error the kernel's adaptive integration aims at for volumes and areas."""

_AXES = (gp_Dir(1.0, 0.0, 0.0), gp_Dir(0.0, 1.0, 0.0), gp_Dir(0.0, 0.0, 1.0))


def world_box(cells: Iterable[Cell], margin: float = WORLD_MARGIN) -> World:
    """A box ``margin`` beyond every coordinate that a surface of the cells puts on each axis.

    A bounded cell lies within the range of its surfaces' coordinates, so it stays ``margin``
    away from this box; an unbounded cell's solid, cut at the box, reaches it.

    Raises:
        UnsupportedSurfaceError: a cell has a general plane or cylinder.
    """
    values: list[list[float]] = [[], [], []]
    for cell in cells:
        for s in cell.surfaces:
            if isinstance(s, AxisPlane):
                values[s.axis].append(s.offset)
            elif isinstance(s, AxisCylinder):
                for axis, centre in zip(other_axes(s.axis), s.center):
                    values[axis] += [centre - s.r, centre + s.r]
            elif not isinstance(s, Plane):
                raise UnsupportedSurfaceError(s)
        if any(isinstance(s, Plane) for s in cell.surfaces):
            # Tilted planes put coordinates where they meet the other planes: the polytope's corners.
            for corner in align(cell).corners():
                for axis in range(3):
                    values[axis].append(corner[axis])
    lo = [min(v, default=0.0) - margin for v in values]
    hi = [max(v, default=0.0) + margin for v in values]
    return (lo[0], hi[0]), (lo[1], hi[1]), (lo[2], hi[2])


def empty_shape() -> TopoDS_Shape:
    """A compound with nothing in it: the solid of an empty cell."""
    compound = TopoDS_Compound()
    BRep_Builder().MakeCompound(compound)
    return compound


def is_void(shape: TopoDS_Shape) -> bool:
    """Whether the shape holds no solid."""
    return not TopExp_Explorer(shape, TopAbs_SOLID).More()


def _cylinder(surface: AxisCylinder, world: World, seam_angle: float) -> TopoDS_Shape:
    """The cylinder's inside, long enough to cross the world box, its seam at ``seam_angle``."""
    axis = surface.axis
    u, v = other_axes(axis)
    base, seam = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    base[u], base[v] = surface.center
    seam[u], seam[v] = math.cos(seam_angle), math.sin(seam_angle)
    lo, hi = world[axis]
    base[axis] = lo - 1.0
    frame = gp_Ax2(gp_Pnt(*base), _AXES[axis], gp_Dir(*seam))
    return BRepPrimAPI_MakeCylinder(frame, surface.r, hi - lo + 2.0).Shape()


def _boolean(operation: type[BRepAlgoAPI_BooleanOperation], a: TopoDS_Shape, b: TopoDS_Shape) -> TopoDS_Shape:
    op = operation(a, b)
    if not op.IsDone():
        raise GeometryError(f"the CAD kernel failed a boolean {operation.__name__}")
    return op.Shape()


def common(a: TopoDS_Shape, b: TopoDS_Shape) -> TopoDS_Shape:
    """The intersection of two shapes.

    Raises:
        GeometryError: the kernel failed the operation.
    """
    if is_void(a) or is_void(b):
        return empty_shape()
    return _boolean(BRepAlgoAPI_Common, a, b)


def cut(a: TopoDS_Shape, b: TopoDS_Shape) -> TopoDS_Shape:
    """``a`` with ``b`` taken away.

    Raises:
        GeometryError: the kernel failed the operation.
    """
    if is_void(a) or is_void(b):
        return a
    return _boolean(BRepAlgoAPI_Cut, a, b)


def fuse(a: TopoDS_Shape, b: TopoDS_Shape) -> TopoDS_Shape:
    """The union of two shapes.

    Raises:
        GeometryError: the kernel failed the operation.
    """
    if is_void(a):
        return b
    if is_void(b):
        return a
    return _boolean(BRepAlgoAPI_Fuse, a, b)


def plane_box(cell: Cell, world: World) -> World:
    """The box of the cell's plane half-spaces, cut at the world box (``lo >= hi`` on an axis: empty).

    Raises:
        UnsupportedSurfaceError: the cell has a general plane or cylinder.
    """
    for h in cell.halfspaces:
        if not isinstance(h.surface, (AxisPlane, AxisCylinder, Plane)):
            raise UnsupportedSurfaceError(h.surface)
    lo, hi = zip(*((max(a, w0), min(b, w1)) for (a, b), (w0, w1) in zip(plane_bounds(cell), world)))
    return (lo[0], hi[0]), (lo[1], hi[1]), (lo[2], hi[2])


def _half_space(plane: Plane, sense: int, world: World) -> TopoDS_Shape:
    """The kept side of a general plane, as a box large enough to hold the world box."""
    normal = [plane.a, plane.b, plane.c]
    length = math.hypot(*normal)  # no underflow to zero for a tiny normal (a = b = 1e-300)
    if not 0.0 < length < math.inf:
        raise GeometryError(f"the plane {plane!r} has no direction: its normal (a, b, c) has length {length:g}")
    normal = [sense * n / length for n in normal]
    centre = [0.5 * (lo + hi) for lo, hi in world]
    size = 4.0 * math.sqrt(sum((hi - lo) ** 2 for lo, hi in world))
    # The world's centre dropped onto the plane, then the box's corner half its size aside.
    along = sum(n * c for n, c in zip(normal, centre)) * sense - plane.d / length
    if not math.isfinite(along):
        raise GeometryError(f"the plane {plane!r} lies too far from the origin to be built")
    foot = [c - sense * along * n for c, n in zip(centre, normal)]
    frame = gp_Ax2(gp_Pnt(*foot), gp_Dir(*normal))
    x, y = frame.XDirection(), frame.YDirection()
    corner = [f - 0.5 * size * (a + b) for f, a, b in zip(foot, (x.X(), x.Y(), x.Z()), (y.X(), y.Y(), y.Z()))]
    return BRepPrimAPI_MakeBox(gp_Ax2(gp_Pnt(*corner), gp_Dir(*normal), x), size, size, size).Shape()


def cell_solid(cell: Cell, world: World | None = None, *, seam_angle: float = SEAM_ANGLE) -> TopoDS_Shape:
    """The cell as an exact solid, cut at the world box (by default :func:`world_box` of the cell).

    The box of its planes is intersected with its inside cylinders, then its outside cylinders
    are cut away, each in the order the cell lists them.

    Raises:
        UnsupportedSurfaceError: the cell has a general cylinder (general planes are cut last).
        GeometryError: the kernel failed a boolean operation.
    """
    world = world_box([cell]) if world is None else world
    box = plane_box(cell, world)
    if any(hi - lo <= 0.0 for lo, hi in box):
        return empty_shape()
    inside = [h.surface for h in cell.halfspaces if h.sense < 0 and isinstance(h.surface, AxisCylinder)]
    outside = [h.surface for h in cell.halfspaces if h.sense > 0 and isinstance(h.surface, AxisCylinder)]
    lo, hi = zip(*box)
    shape = BRepPrimAPI_MakeBox(gp_Pnt(*lo), gp_Pnt(*hi)).Shape()
    for c in inside:
        shape = common(shape, _cylinder(c, world, seam_angle))
    for c in outside:
        shape = cut(shape, _cylinder(c, world, seam_angle))
    for h in cell.halfspaces:
        if isinstance(h.surface, Plane):
            shape = common(shape, _half_space(h.surface, h.sense, world))
    return shape


def part_solid(part: Part | Sequence[Cell], world: World | None = None) -> TopoDS_Shape:
    """The union of a part's cells as one shape (cut at the world box of all its cells).

    Raises:
        UnsupportedSurfaceError: a cell has a general plane or cylinder.
        GeometryError: the kernel failed a boolean operation.
    """
    cells = tuple(part.cells if isinstance(part, Part) else part)
    world = world_box(cells) if world is None else world
    return functools.reduce(fuse, (cell_solid(c, world) for c in cells), empty_shape())


def shape_volume(shape: TopoDS_Shape) -> float:
    """The shape's volume (mm^3), by the kernel's adaptive integration over its faces."""
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props, INTEGRATION_EPS)
    return float(props.Mass())


def shape_area(shape: TopoDS_Shape) -> float:
    """The area of the shape's faces (mm^2)."""
    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(shape, props, INTEGRATION_EPS)
    return float(props.Mass())


def shape_tolerance(shape: TopoDS_Shape) -> float:
    """The largest tolerance of the shape's vertices, edges and faces (mm); 0 for an empty shape.

    Booleans widen the tolerance of an edge they could only approximate; a result with wide
    edges has its volume and areas off by about that much times its area.
    """
    return 0.0 if is_void(shape) else float(ShapeAnalysis_ShapeTolerance().Tolerance(shape, 1))


def reaches_world(shape: TopoDS_Shape, world: World, within: float = 1.0) -> bool:
    """Whether the shape comes within ``within`` mm of a side of the world box (it is unbounded)."""
    if is_void(shape):
        return False
    bounds = Bnd_Box()
    BRepBndLib.Add_s(shape, bounds, False)
    low, high = bounds.CornerMin(), bounds.CornerMax()
    extent = ((low.X(), high.X()), (low.Y(), high.Y()), (low.Z(), high.Z()))
    return any(a <= lo + within or b >= hi - within for (a, b), (lo, hi) in zip(extent, world))
