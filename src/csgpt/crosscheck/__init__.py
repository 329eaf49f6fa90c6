"""Cross-checks of the core against real OpenMC, which runs in an environment of its own."""

from csgpt.crosscheck.bridge import OpenMCResult, Slice, find_openmc_python, run_openmc

__all__ = ["OpenMCResult", "Slice", "find_openmc_python", "run_openmc"]
