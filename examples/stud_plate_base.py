# reuse: S4 S7
import openmc
S1 = openmc.XPlane(x0=0.0)
S2 = openmc.YPlane(y0=0.0)
S3 = openmc.ZPlane(z0=0.0)
S4 = openmc.ZPlane(z0=5.0)
S5 = openmc.YPlane(y0=30.0)
S6 = openmc.XPlane(x0=20.0)
C1 = openmc.Cell(region=+S1 & +S2 & +S3 & -S4 & -S5 & -S6)
S7 = openmc.ZPlane(z0=7.0)
S8 = openmc.ZCylinder(x0=15.0, y0=5.0, r=3.0)
C2 = openmc.Cell(region=-S7 & +S4 & -S8)
S9 = openmc.ZCylinder(x0=15.0, y0=15.0, r=3.0)
C3 = openmc.Cell(region=-S7 & -S9 & +S4)
