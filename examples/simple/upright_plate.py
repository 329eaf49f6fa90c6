# reuse: S6
import openmc
S1 = openmc.XPlane(x0=0.0)
S2 = openmc.XPlane(x0=40.0)
S3 = openmc.YPlane(y0=0.0)
S4 = openmc.YPlane(y0=10.0)
S5 = openmc.ZPlane(z0=0.0)
S6 = openmc.ZPlane(z0=120.0)
C1 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6)
