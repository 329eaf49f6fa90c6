"""The script format: parts and training pairs as OpenMC Python scripts, written and safely read."""

from csgpt.script.canonical import canonical_script
from csgpt.script.model import Script
from csgpt.script.reader import Limits, read_completion, read_completion_file, read_script, read_script_file
from csgpt.script.writer import format_number, reused_surfaces, write_pair, write_script

__all__ = [
    "Limits",
    "Script",
    "canonical_script",
    "format_number",
    "read_completion",
    "read_completion_file",
    "read_script",
    "read_script_file",
    "reused_surfaces",
    "write_pair",
    "write_script",
]
