"""``csgpt export SCRIPT [COMPLETION] -o part.step|part.stl|part.glb``: exact solids for CAD programs."""

from __future__ import annotations

import argparse
from typing import Any

from csgpt.cli.render import add_part_arguments, load_part

__all__ = ["add_parser"]


def add_parser(sub: Any) -> None:
    p = sub.add_parser("export", help="write a part as STEP (exact solid), STL or GLB (coloured cells)")
    add_part_arguments(p)
    p.add_argument("-o", "--output", required=True, help="the file to write: .step/.stp, .stl or .glb")
    p.add_argument("--only-output", action="store_true", help="write the output cells alone")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from csgpt.cad.export import export_part

    input_cells, output_cells = load_part(args)
    report = export_part(input_cells, output_cells, args.output, only_output=args.only_output)
    measured = "read back" if report.format == "step" else "meshed"
    print(
        f"wrote {report.path}: {report.cells} cells, volume {report.volume:.3f} mm^3, {measured} "
        f"{report.file_volume:.3f} mm^3 (relative difference {report.relative_error:.1e}, "
        f"allowed {report.tolerance:.0e})"
    )
    if not report.ok:
        print(f"csgpt export: {report.path} does not hold the cells' volume: the CAD kernel went wrong on this part")
        return 1
    return 0
