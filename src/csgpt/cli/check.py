"""``csgpt check SCRIPT [COMPLETION]``: volumes, overlaps, contacts and connectivity of a part."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from csgpt.cad.checks import check_cells
from csgpt.csg.checks import PartCheck
from csgpt.script import Script, read_completion_file, read_script_file
from csgpt.script.reader import Limits
from csgpt.script.reuse import unused_surfaces

__all__ = ["add_parser", "check_report", "format_report"]


def add_parser(sub: Any) -> None:
    p = sub.add_parser("check", help="check a part script: volumes, overlaps, contacts, connectivity")
    p.add_argument("script", help="a part script (for example examples/boss_plate.py)")
    p.add_argument("completion", nargs="?", help="a completion script that continues SCRIPT")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(run=run)


def _number(x: float) -> float | str:
    return x if math.isfinite(x) else "inf"


def check_report(script: Script, completion: Script | None = None, source: str = "") -> dict[str, Any]:
    """Check a part (and a completion of it) and return the report as plain data."""
    cells = script.cells + (completion.cells if completion else ())

    result: PartCheck = check_cells(cells)

    def name(i: int) -> str:
        return f"C{i + 1}"

    report: dict[str, Any] = {
        "source": source,
        "cells": [
            {
                "name": name(i),
                "volume": _number(v),
                "bounded": b,
                "part": "completion" if i >= len(script.cells) else "input",
            }
            for i, (v, b) in enumerate(zip(result.volumes, result.bounded))
        ],
        "overlaps": [{"cells": [name(i), name(j)], "volume": v} for (i, j), v in result.overlaps.items()],
        "contacts": [{"cells": [name(i), name(j)], "area": _number(a)} for (i, j), a in result.contacts.items()],
        "components": [[name(i) for i in group] for group in result.components],
        "connected": result.connected,
        "overlap_free": result.overlap_free,
        "cells_valid": result.cells_valid,
        "valid": result.valid,
    }
    if completion is not None:
        names = {s: n for n, s in script.names.items()}
        report["reuse_missing"] = [names.get(s, repr(s)) for s in unused_surfaces(completion.cells, script.reuse)]
        report["valid"] = report["valid"] and not report["reuse_missing"]
    return report


def format_report(report: dict[str, Any]) -> str:
    """The report as a person reads it."""
    lines = [f"{report['source']}: {len(report['cells'])} cells"]
    split = "reuse_missing" in report
    lines.append(f"  {'cell':<6}{'volume mm^3':>14}  bounded" + ("  from" if split else ""))
    for c in report["cells"]:
        volume = c["volume"] if isinstance(c["volume"], str) else f"{c['volume']:.3f}"
        row = f"  {c['name']:<6}{volume:>14}  {'yes' if c['bounded'] else 'NO':<7}"
        lines.append(row + (f"  {c['part']}" if split else "").rstrip())
    overlaps = ", ".join(f"{'-'.join(o['cells'])} {o['volume']:.3f} mm^3" for o in report["overlaps"])
    lines.append(f"  overlaps: {overlaps or 'none'}")
    contacts = ", ".join(
        f"{'-'.join(c['cells'])} {c['area'] if isinstance(c['area'], str) else format(c['area'], '.3f')} mm^2"
        for c in report["contacts"]
    )
    lines.append(f"  contacts: {contacts or 'none'}")
    groups = " | ".join(" ".join(g) for g in report["components"])
    lines.append(
        f"  connected: {'yes' if report['connected'] else 'NO'} ({len(report['components'])} component(s): {groups})"
    )
    if "reuse_missing" in report:
        lines.append(f"  reuse surfaces not used by the completion: {' '.join(report['reuse_missing']) or 'none'}")
    problems = [
        word
        for word, ok in (
            ("cells disconnected", report["connected"]),
            ("cells overlap", report["overlap_free"]),
            ("a cell is unbounded or empty", report["cells_valid"]),
            ("reuse surfaces unused", not report.get("reuse_missing")),
        )
        if not ok
    ]
    lines.append(f"  verdict: {'valid' if report['valid'] else 'INVALID: ' + ', '.join(problems)}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    script = read_script_file(args.script, Limits())
    completion = None
    if args.completion:
        completion = read_completion_file(args.completion, script, Limits())
    report = check_report(script, completion, source=args.script)
    print(json.dumps(report, indent=2) if args.json else format_report(report))
    return 0 if report["valid"] else 1
