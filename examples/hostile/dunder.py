import openmc
S1 = openmc.XPlane(x0=().__class__.__base__)
C1 = openmc.Cell(region=+S1)
