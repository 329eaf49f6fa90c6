# reuse: S2 S6 S7
# text: boss on top and a side port
import openmc
S1 = openmc.XPlane(x0=0.0)
S2 = openmc.XPlane(x0=40.0)
S3 = openmc.YPlane(y0=0.0)
S4 = openmc.YPlane(y0=40.0)
S5 = openmc.ZPlane(z0=0.0)
S6 = openmc.ZPlane(z0=40.0)
S7 = openmc.XCylinder(y0=20.0, z0=20.0, r=6.0)
S8 = openmc.YCylinder(x0=20.0, z0=20.0, r=6.0)
S9 = openmc.ZCylinder(x0=12.0, y0=12.0, r=4.0)
C1 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6 & +S7 & +S8 & +S9)
