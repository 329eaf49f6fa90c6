"""Parts that the project makes itself, for the demo, the tests and the benchmarks."""

from __future__ import annotations

from collections.abc import Callable

from csgpt.csg.cells import Cell, Halfspace, Part
from csgpt.csg.shapes import box, capped_cylinder, cylinder
from csgpt.csg.surfaces import Plane, XPlane, YPlane, ZCylinder, ZPlane

__all__ = [
    "EXAMPLES",
    "boss_plate",
    "bracket",
    "chamfered_block",
    "flange",
    "manifold",
    "pillar_block",
    "stepped_shaft",
    "stud_plate",
]


def boss_plate() -> Part:
    """The paper's Figure 3: a 40 x 20 x 10 plate with a cylindrical boss on top."""
    return Part((box((0, 0, 0), (40, 20, 10)), capped_cylinder(2, (20, 10), 6, 10, 25)))


def bracket() -> Part:
    """An L bracket: a base plate with two holes and an upright with one."""
    base = box((0, 0, 0), (60, 40, 8), holes=[cylinder(2, (20, 20), 5), cylinder(2, (45, 20), 5)])
    upright = box((0, 0, 8), (8, 40, 50), holes=[cylinder(0, (20, 30), 6)])
    return Part((base, upright))


def flange() -> Part:
    """A flange: a bored disc with four bolt holes and a hub on top."""
    disc = capped_cylinder(2, (0, 0), 40, 0, 10, bore=8)
    bolts = tuple(Halfspace(cylinder(2, c, 4), 1) for c in ((28, 0), (0, 28), (-28, 0), (0, -28)))
    disc = Cell(disc.halfspaces + bolts)
    hub = capped_cylinder(2, (0, 0), 16, 10, 30, bore=8)
    return Part((disc, hub))


def stepped_shaft() -> Part:
    """A shaft of three diameters along x."""
    return Part(
        (
            capped_cylinder(0, (0, 0), 10, 0, 30),
            capped_cylinder(0, (0, 0), 15, 30, 70),
            capped_cylinder(0, (0, 0), 8, 70, 110),
        )
    )


def manifold() -> Part:
    """A block crossed by holes along all three axes, with a boss and a side port."""
    block = box(
        (0, 0, 0),
        (40, 40, 40),
        holes=[cylinder(0, (20, 20), 6), cylinder(1, (20, 20), 6), cylinder(2, (12, 12), 4)],
    )
    boss = capped_cylinder(2, (28, 28), 7, 40, 52, bore=3)
    port = capped_cylinder(0, (20, 20), 10, 40, 50, bore=6)
    return Part((block, boss, port))


def pillar_block() -> Part:
    """Ten cells: a base of four tiles (one with a hole), four corner pillars and two ribs."""
    tiles = [
        box((0, 0, 0), (30, 30, 10), holes=[cylinder(2, (15, 15), 5)]),
        box((30, 0, 0), (60, 30, 10)),
        box((0, 30, 0), (30, 60, 10)),
        box((30, 30, 0), (60, 60, 10)),
    ]
    pillars = [capped_cylinder(2, c, 4, 10, 40) for c in ((6, 6), (54, 6), (6, 54), (54, 54))]
    ribs = [box((10, 28, 10), (50, 32, 20)), box((28, 10, 10), (32, 28, 20), holes=[cylinder(0, (19, 15), 2)])]
    return Part((*tiles, *pillars, *ribs))


def stud_plate() -> Part:
    """A 20 x 30 x 5 plate with six studs on top, written as the synthetic toy bricks are.

    The half-spaces come in the order GEOUNED gives the synthetic parts, so its first three
    cells are an input that the shipped model has learnt to complete (more studs on the top).
    """

    def stud(x: float, y: float, order: int) -> Cell:
        top, bottom, side = Halfspace(ZPlane(7), -1), Halfspace(ZPlane(5), 1), Halfspace(ZCylinder(x, y, 3), -1)
        return Cell(((top, bottom, side), (top, side, bottom), (side, top, bottom))[order])

    plate = Cell(
        (
            Halfspace(XPlane(0), 1),
            Halfspace(YPlane(0), 1),
            Halfspace(ZPlane(0), 1),
            Halfspace(ZPlane(5), -1),
            Halfspace(YPlane(30), -1),
            Halfspace(XPlane(20), -1),
        )
    )
    studs = [stud(15, 5, 0), stud(15, 15, 1), stud(5, 25, 1), stud(5, 15, 1), stud(5, 5, 2), stud(15, 25, 1)]
    return Part((plate, *studs))


def chamfered_block() -> Part:
    """A 60 x 40 x 12 plate with a hole and three chamfered top edges, and a wedge on top.

    The tilted planes are written as the script format writes them (unit normals, first component
    positive): two chamfers of slope 3 in 4 across x and one of 45 degrees across y, the wedge's
    slope continuing the chamfer at ``x = 60``. Each cell keeps its axis-aligned bounding planes,
    as GEOUNED writes its cells, so the tilted planes only cut further.
    """
    left = Plane(0.6, 0.0, -0.8, -7.2)  # through (0, 9) and (4, 12) in x, z
    right = Plane(0.6, 0.0, 0.8, 43.2)  # through (56, 12) and (60, 9)
    front = Plane(0.0, 0.707107, -0.707107, -5.656854)  # through (0, 8) and (4, 12) in y, z
    plate = box((0, 0, 0), (60, 40, 12), holes=[cylinder(2, (20, 20), 6)])
    plate = Cell(plate.halfspaces + (Halfspace(left, 1), Halfspace(right, -1), Halfspace(front, 1)))
    wedge = Cell(box((36, 10, 12), (56, 30, 27)).halfspaces + (Halfspace(right, -1),))
    return Part((plate, wedge))


EXAMPLES: dict[str, Callable[[], Part]] = {
    "boss_plate": boss_plate,
    "bracket": bracket,
    "flange": flange,
    "stepped_shaft": stepped_shaft,
    "manifold": manifold,
    "stud_plate": stud_plate,
    "pillar_block": pillar_block,
    "chamfered_block": chamfered_block,
}
"""Every example part by name."""
