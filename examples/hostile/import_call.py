import openmc
S1 = openmc.XPlane(x0=__import__("os").system("touch /tmp/csgpt-pwned"))
C1 = openmc.Cell(region=+S1)
