"""Build the real-part source folders: every STEP file of each real source through `csgpt convert`.

    .venv/bin/python scripts/build_real_parts.py [-o build/real-parts] [--sources mfcad abc-large kicad]
        [--surfaces aligned|planes] [--workers 2]

(`make real-parts` runs it with the defaults.) Each source gets a folder of its own,
`<out>/<source>/`: the parts, `manifest.jsonl` (every file converted or rejected with its
reason) and `source.json` (where the files are, their licence, the options). The sources:
MFCAD and the large ABC parts from ../shared/data, and KiCad's models from
/usr/share/kicad/3dmodels (`make kicad` installs them); every source keeps parts of 2..100 cells.
A source whose files are absent is skipped, saying what installs it. Stopped (Ctrl-C, a kill)
and started again, the build goes on where it stopped; started with other options on the same
folder, it refuses (give another -o). `bench/real_parts_speed.py` times it.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from csgpt.convert.convert import SURFACE_FILTERS
from csgpt.convert.sources import REAL_SOURCES, build_source
from csgpt.errors import CsgptError

ROOT = Path(__file__).resolve().parents[1]


def source_folder(name: str, shared: Path | None) -> Path:
    """Where a source's files are: ../shared/data beside the repository, or where ``shared`` says."""
    folder = Path(REAL_SOURCES[name].folder)
    if folder.is_absolute():
        return folder
    if shared is not None:
        return shared / folder.name
    return (ROOT / folder).resolve()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-o", "--output", type=Path, default=ROOT / "build" / "real-parts", help="a folder per source here")
    p.add_argument("--sources", nargs="+", choices=list(REAL_SOURCES), default=list(REAL_SOURCES))
    p.add_argument("--shared", type=Path, default=None, help="the folder of MFCAD's and ABC's files (../shared/data)")
    p.add_argument("--surfaces", choices=SURFACE_FILTERS, default=None, help="the surface filter (default: aligned)")
    p.add_argument("--workers", type=int, default=2, help="worker processes")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)

    failed = False
    for name in args.sources:
        start = time.perf_counter()
        try:
            summary = build_source(
                REAL_SOURCES[name],
                args.output / name,
                source_folder(name, args.shared),
                args.surfaces,
                workers=args.workers,
                progress=not args.no_progress,
            )
        except CsgptError as e:
            print(f"build_real_parts: {name} skipped: {e}", file=sys.stderr)
            failed = True
            continue
        for problem in summary.problems:
            print(f"build_real_parts: {problem}", file=sys.stderr)
        rejected = ", ".join(f"{k} {v}" for k, v in sorted(summary.rejected.items())) or "none"
        print(
            f"{name}: converted {summary.converted}, rejected {sum(summary.rejected.values())} ({rejected}), "
            f"already done {summary.skipped}; {time.perf_counter() - start:.1f} s; {args.output / name}"
        )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
