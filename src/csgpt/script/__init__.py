"""The script format: parts and training pairs as OpenMC Python scripts, written and safely read.

Each rule of the format has one module: the lines and their names (:mod:`~csgpt.script.lines`), the
header's reuse and text lines (:mod:`~csgpt.script.header`), which surfaces a completion must use
(:mod:`~csgpt.script.reuse`), numbers and canonical surfaces (:mod:`~csgpt.script.writer`), and what
the reader accepts (:mod:`~csgpt.script.reader`).
"""

from csgpt.script.canonical import canonical_script
from csgpt.script.header import reuse_names
from csgpt.script.model import Script
from csgpt.script.reader import Limits, read_completion, read_completion_file, read_script, read_script_file
from csgpt.script.reuse import named_surfaces, undefined_names, unused_surfaces
from csgpt.script.writer import format_number, reused_surfaces, write_pair, write_script

__all__ = [
    "Limits",
    "Script",
    "canonical_script",
    "format_number",
    "named_surfaces",
    "read_completion",
    "read_completion_file",
    "read_script",
    "read_script_file",
    "reuse_names",
    "reused_surfaces",
    "undefined_names",
    "unused_surfaces",
    "write_pair",
    "write_script",
]
