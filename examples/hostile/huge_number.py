import openmc
S1 = openmc.XPlane(x0=1e300)
C1 = openmc.Cell(region=+S1)
