# reuse: S6 S9
# text: wedge on top
import openmc
S1 = openmc.XPlane(x0=0.0)
S2 = openmc.XPlane(x0=60.0)
S3 = openmc.YPlane(y0=0.0)
S4 = openmc.YPlane(y0=40.0)
S5 = openmc.ZPlane(z0=0.0)
S6 = openmc.ZPlane(z0=12.0)
S7 = openmc.ZCylinder(x0=20.0, y0=20.0, r=6.0)
S8 = openmc.Plane(a=0.6, b=0.0, c=-0.8, d=-7.2)
S9 = openmc.Plane(a=0.6, b=0.0, c=0.8, d=43.2)
S10 = openmc.Plane(a=0.0, b=0.707107, c=-0.707107, d=-5.656854)
C1 = openmc.Cell(region=+S1 & -S2 & +S3 & -S4 & +S5 & -S6 & +S7 & +S8 & -S9 & +S10)
