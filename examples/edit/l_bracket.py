# An L bracket of csgpt synth --edits (seed 0, edit-000540), converted by csgpt convert: a part for csgpt edit
import openmc
S1 = openmc.ZPlane(z0=0.0)
S2 = openmc.XCylinder(y0=15.0, z0=17.0, r=2.5)
S3 = openmc.XPlane(x0=0.0)
S4 = openmc.ZPlane(z0=30.0)
S5 = openmc.YPlane(y0=0.0)
S6 = openmc.YPlane(y0=30.0)
S7 = openmc.XPlane(x0=5.0)
C1 = openmc.Cell(region=+S1 & +S2 & +S3 & -S4 & +S5 & -S6 & -S7)
S8 = openmc.ZPlane(z0=5.0)
S9 = openmc.XPlane(x0=100.0)
C2 = openmc.Cell(region=+S7 & +S1 & -S8 & +S5 & -S6 & -S9)
