"""csgpt: complete mechanical parts in exact constructive solid geometry with a language model.

The CSG core (:mod:`csgpt.csg`) and the script format (:mod:`csgpt.script`) need numpy only;
the CAD kernel, FreeCAD, torch and the web server are optional and imported where used.
"""

__version__ = "0.1.0"
__all__ = ["__version__"]
