import openmc
S1 = openmc.XPlane(x0=0.0)
C1 = openmc.Cell(region=+S1 & -S9)
