"""The exact CSG core: surfaces, cells, parts and their geometry checks (numpy only)."""

from csgpt.csg.cells import Cell, Halfspace, Part
from csgpt.csg.checks import PartCheck, check_part, components, is_connected
from csgpt.csg.contact import adjacent, contact_area, touching
from csgpt.csg.surfaces import (
    AxisCylinder,
    AxisPlane,
    Cylinder,
    Plane,
    Surface,
    XCylinder,
    XPlane,
    YCylinder,
    YPlane,
    ZCylinder,
    ZPlane,
    coincide,
)
from csgpt.csg.volume import cell_volume, is_bounded, is_empty, overlap_volume


def clear_caches() -> None:
    """Forget what the core keeps of the cells seen so far (readings, corners, breakpoints): to time it cold."""
    from csgpt.csg.aligned import align, tilt_of
    from csgpt.csg.events import fixed_corners, tilted_events
    from csgpt.csg.polytope import clear_corners

    align.cache_clear()
    tilt_of.cache_clear()
    clear_corners()
    tilted_events.cache_clear()
    fixed_corners.cache_clear()


__all__ = [
    "AxisCylinder",
    "AxisPlane",
    "Cell",
    "Cylinder",
    "Halfspace",
    "Part",
    "PartCheck",
    "Plane",
    "Surface",
    "XCylinder",
    "XPlane",
    "YCylinder",
    "YPlane",
    "ZCylinder",
    "ZPlane",
    "adjacent",
    "cell_volume",
    "check_part",
    "clear_caches",
    "coincide",
    "components",
    "contact_area",
    "is_bounded",
    "is_connected",
    "is_empty",
    "overlap_volume",
    "touching",
]
