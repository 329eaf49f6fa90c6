"""Pictures of parts, and meshes of them for 3D files.

:func:`render` draws four views of a part, the input cells grey and the output cells in colour,
by casting rays through the exact cells (numpy only); :func:`write_png` saves them. The meshes
for GLB files (:mod:`csgpt.cad.tessellate`, written by :mod:`csgpt.render.glb`) come from the CAD
kernel (the ``cad`` extra).
"""

from csgpt.render.png import encode_png, write_png
from csgpt.render.views import VIEWS, RenderOptions, View, render

__all__ = ["VIEWS", "RenderOptions", "View", "encode_png", "render", "write_png"]
