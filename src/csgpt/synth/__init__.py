"""Synthetic mechanical parts: families of parametric parts written as STEP files (``csgpt synth``).

:mod:`csgpt.synth.families` draws and checks each family's parameters and lists its boxes and
cylinders (numpy only); :mod:`csgpt.synth.generate` builds them with the CAD kernel and writes
the corpus and its manifest. Importing this package is cheap.
"""

__all__: list[str] = []
