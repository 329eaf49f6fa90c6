"""The box of a cell with tilted planes: where a bound lies on an axis plane, it is that plane's to the last bit."""

from csgpt.csg.aligned import bounding_box
from csgpt.script import read_script

# The first cell of a real ABC part in inches (00001748), its x cut by two tilted planes: the
# corners solved with them put its top at z = 12.700000000000001, not at its own plane's 12.7.
CHAMFERED = """# reuse: S4
import openmc
S1 = openmc.ZPlane(z0=0.0)
S2 = openmc.ZCylinder(x0=24.638, y0=6.35, r=3.81)
S3 = openmc.ZCylinder(x0=1.27, y0=6.35, r=3.81)
S4 = openmc.ZPlane(z0=12.7)
S5 = openmc.YPlane(y0=2.54)
S6 = openmc.YPlane(y0=2.794)
S7 = openmc.Plane(a=0.182574, b=-0.983192, c=0.0, d=-2.26544)
S8 = openmc.Plane(a=0.182574, b=0.983192, c=0.0, d=6.995567)
C1 = openmc.Cell(region=+S1 & +S2 & +S3 & -S4 & +S5 & -S6 & +S7 & -S8)
S9 = openmc.XPlane(x0=25.908)
S10 = openmc.XPlane(x0=0.0)
S11 = openmc.YPlane(y0=0.0)
C2 = openmc.Cell(region=-S9 & +S10 & -S5 & +S11 & +S1 & -S4)
"""


def test_a_bound_on_an_axis_plane_is_that_planes_exactly():
    part = read_script(CHAMFERED)
    lo, hi = bounding_box(part.cells[:1])
    assert (lo[2], hi[2]) == (0.0, 12.7) and (lo[1], hi[1]) == (2.54, 2.794)
    assert 1.26 < lo[0] < 1.28 and 24.63 < hi[0] < 24.65  # x is the tilted planes' own: a corner, not a plane


def test_the_top_face_of_a_chamfered_part_is_the_top_of_its_box():
    from csgpt.complete.inputs import face_envelope
    from csgpt.script.reuse import input_sides

    part = read_script(CHAMFERED)
    envelope = face_envelope(part, part.reuse, input_sides(part.cells, part.reuse))
    assert envelope is not None
    assert bounding_box(envelope.cells) == ([0.0, 0.0, 0.0], [25.908, 2.794, 12.7])
