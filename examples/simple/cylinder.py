# reuse: S3
import openmc
S1 = openmc.ZCylinder(x0=0.0, y0=0.0, r=15.0)
S2 = openmc.ZPlane(z0=0.0)
S3 = openmc.ZPlane(z0=8.0)
C1 = openmc.Cell(region=-S1 & +S2 & -S3)
