import openmc
for i in range(10**12):
    S1 = openmc.XPlane(x0=1.0)
