"""Complete parts at their top face, as a designer picks it, and measure whether the answer is on it.

    python bench/picked_faces.py [--real N] [--kicad N] [--seeds 1] [--time-limit 60] [--model DIR] [--json FILE]
        [--face top|step]

The inputs are the plain ones of examples/simple/ and, where ../shared/data is present, the first
N real parts of each of its folders (STEP, converted once as ``csgpt complete`` converts them:
tilted planes kept, so the unsupported folder gives the parts whose faces are all planes and
axis-parallel cylinders). ``--kicad N`` adds N of KiCad's 3D models with tilted planes (``make
kicad``): one from each series folder in turn, the first folders by name, each drawn (seed 0)
among its files whose STEP text shows tilted planes, no other unsupported face and at most 80
faces: chip packages, connectors, pin headers with chamfered pins. Each is completed at
the first of its outer faces (:func:`csgpt.complete.inputs.outer_faces`: its top face) with the
CLI's settings (cut to fit), once with the completion built on the face (``on_faces``) and once
without, for each seed. With ``--face step``, each is completed instead at a step's lower level
(:func:`step_face`: a plane inside the part that cells stand on over part of it), where the
part has one; parts without are left out. For each run it reports whether a candidate passed, the seconds, and
how much of the completion's volume lies on the far side of the face from the input: the share
a designer means by "on the top face" (1.0: all of it above), whether it stays within the
face's footprint rather than running past its edges or over its openings, how far it reaches past
(:mod:`csgpt.complete.footprint`), and how far the cells the model wrote reached when the answer
is them cut back to the face. Run it alone: another job on the cores makes the seconds meaningless.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
import time
from pathlib import Path

from csgpt.complete import DecodingConfig, complete, load_model
from csgpt.complete.footprint import footprint, stays
from csgpt.complete.inputs import outer_faces, read_input
from csgpt.convert.step_text import scan_step
from csgpt.csg.cells import Cell
from csgpt.csg.surfaces import AxisPlane
from csgpt.csg.volume import cell_volume
from csgpt.script import Script
from csgpt.script.reuse import input_sides

ROOT = Path(__file__).resolve().parents[1]
SIMPLE = sorted((ROOT / "examples" / "simple").glob("*.py"))
REAL = ROOT.parent / "shared" / "data"
REAL_FOLDERS = ("abc-aligned-large", "mfcad-aligned", "abc-unsupported")
KICAD = Path("/usr/share/kicad/3dmodels")
KICAD_MOST_FACES = 80


def inputs(real: int, kicad: int) -> list[tuple[str, Script]]:
    """The plain inputs, then the first ``real`` parts of each real folder that convert, then
    ``kicad`` of KiCad's models with tilted planes."""
    found = [(p.stem, read_input(p)) for p in SIMPLE]
    if real and not REAL.is_dir():
        print(f"{REAL} is absent: no real parts from it", file=sys.stderr)
    elif real:
        for folder in REAL_FOLDERS:
            found += _converted(sorted((REAL / folder).glob("*.step")), real, folder)
    if kicad and not KICAD.is_dir():
        print(f"{KICAD} is absent (`make kicad`): no KiCad models", file=sys.stderr)
    elif kicad:
        found += _converted(kicad_with_tilted_planes(), kicad, "kicad")
    return found


def _converted(paths: list[Path], count: int, label: str) -> list[tuple[str, Script]]:
    """The first ``count`` of ``paths`` that convert, named ``label/stem``."""
    found: list[tuple[str, Script]] = []
    for path in paths:
        if len(found) == count:
            break
        try:
            found.append((f"{label}/{path.stem}", read_input(path)))
        except Exception as e:  # a part GEOUNED cannot convert is not this benchmark's subject
            print(f"{path.name}: skipped, {e}", file=sys.stderr)
    return found


def kicad_with_tilted_planes() -> list[Path]:
    """One KiCad model of each series folder (by name), drawn among those whose STEP text shows
    tilted planes and no face the planes filter refuses, with at most 80 faces."""
    rng = random.Random(0)
    picked = []
    for folder in sorted(p for p in KICAD.iterdir() if p.is_dir()):
        fit = []
        for path in sorted(folder.glob("*.step")):
            text = scan_step(path)
            if text is None or text.unsupported("planes") or not text.faces.get("tilted plane"):
                continue
            if sum(text.faces.values()) <= KICAD_MOST_FACES:
                fit.append(path)
        if fit:
            picked.append(rng.choice(fit))
    return picked


def share_beyond(result, face) -> float | None:
    """The share of the completion's volume on the far side of the face (a surface of the input as
    given) from the input; None when a cell is one the exact volume does not read (a tilted plane)."""
    sides = input_sides(result.part_input_cells, (face,))
    cells = result.cells
    if not sides or not all(c.core_supported for c in cells):
        return None
    total = sum(cell_volume(c) for c in cells)
    beyond = sum(cell_volume(c & Cell(tuple(-h for h in sides))) for c in cells)
    return beyond / total if total > 0 else None


def reach_past(result, face) -> float | None:
    """How far (mm) the completion reaches past the footprint of the face it is built on (a
    surface of the input as given; :mod:`csgpt.complete.footprint`), measured where the part is;
    0.0 when it stays within; None when the footprint or the completion's boxes cannot be read."""
    sides = input_sides(result.part_input_cells, (face,))
    print_ = footprint(result.part_input_cells, sides)
    return None if print_ is None else print_.overhang(result.cells)


def step_face(script: Script) -> tuple[str, str, str] | None:
    """A step's lower level: the first plane (the top faces of z planes first) with input cells on
    both sides that has an outside side (:func:`csgpt.script.reuse.input_sides`), as
    (name, side, ``z = 5``); None when the part has none."""
    found = []
    for name, plane in script.names.items():
        if not isinstance(plane, AxisPlane):
            continue
        bounded = [c for c in script.cells if plane in c.surfaces]
        senses = {h.sense for c in bounded for h in c.halfspaces if h.surface == plane}
        if senses != {-1, 1} or not (sides := input_sides(script.cells, (plane,))):
            continue
        (side,) = sides
        up = plane.axis == 2 and side.sense < 0
        found.append((not up, name, "top" if up else "level", f"{'xyz'[plane.axis]} = {plane.offset:g}"))
    return min(found)[1:] if found else None


def run(
    parts: list[tuple[str, Script]],
    model: str | None,
    seeds: int,
    time_limit: float,
    settings=(False, True),
    at: str = "top",
) -> list[dict]:
    loaded = load_model(model) if model else None
    rows = []
    for name, script in parts:
        faces = outer_faces(script) if at == "top" else [f for f in [step_face(script)] if f]
        if not faces:
            print(f"{name}: no {'outer face' if at == 'top' else 'step'}, skipped")
            continue
        face, side, where = faces[0]
        for on_faces in settings:
            for seed in range(seeds):
                start = time.perf_counter()
                result = complete(
                    script, reuse=[face], model=loaded, seed=seed, time_limit=time_limit, fit=True, on_faces=on_faces
                )
                row = {
                    "part": name,
                    "face": f"{face} {side} ({where})",
                    "on_faces": on_faces,
                    "seed": seed,
                    "passed": result.best is not None,
                    "seconds": round(time.perf_counter() - start, 2),
                    "beyond": None,
                    "stays": None,
                    "reach": None,
                    "trimmed": None,
                    "note": "",
                }
                if result.best is not None:
                    beyond = share_beyond(result, script.names[face])
                    row["beyond"] = None if beyond is None else round(beyond, 3)
                    reach = reach_past(result, script.names[face])
                    row["reach"] = None if reach is None else round(reach, 3)
                    row["stays"] = None if reach is None else stays(reach)
                    row["note"] = result.note or "(the describer cannot read it)"
                    row["trimmed"] = getattr(result.best, "trimmed", None)  # what the model wrote reached past it
                rows.append(row)
                print(
                    f"{name} at {row['face']}, on_faces={on_faces}, seed {seed}: passed={row['passed']} "
                    f"{row['seconds']} s, beyond {row['beyond']}, stays {row['stays']} "
                    f"(reaches {row['reach']} mm past; cut back from {row.get('trimmed')}): {row['note']}",
                    flush=True,
                )
    return rows


def summary(rows: list[dict]) -> None:
    """A table by setting, then by source (plain, or the real folder) under each setting."""
    print(
        "| built on the face | inputs | runs | passed | on the face (share beyond >= 0.5) "
        "| within the face's footprint (those cut back to it) | seconds median / max |"
    )
    print("|---|---|---|---|---|---|---|")
    sources = sorted({_source(r) for r in rows})
    for on_faces in (False, True):
        mine = [r for r in rows if r["on_faces"] is on_faces]
        for source in ("all", *sources) if len(sources) > 1 else ("all",):
            some = [r for r in mine if source in ("all", _source(r))]
            if some:
                print(f"| {'yes' if on_faces else 'no'} | {source} | {_line(some)} |")


def _source(row: dict) -> str:
    return row["part"].split("/")[0] if "/" in row["part"] else "plain"


def _line(rows: list[dict]) -> str:
    passed = [r for r in rows if r["passed"]]
    on = [r for r in passed if r["beyond"] is not None and r["beyond"] >= 0.5]
    within = [r for r in passed if r["stays"]]
    cut = [r for r in within if r.get("trimmed")]
    seconds = [r["seconds"] for r in rows]
    return (
        f"{len(rows)} | {len(passed)} | {len(on)} | {len(within)} ({len(cut)} cut back) "
        f"| {statistics.median(seconds):.1f} / {max(seconds):.1f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--real", type=int, default=5, help="real parts of each folder of ../shared/data (0: none)")
    parser.add_argument("--kicad", type=int, default=0, help="KiCad models with tilted planes (0: none)")
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--time-limit", type=float, default=DecodingConfig().time_limit)
    parser.add_argument("--model", help="a model folder (default: the shipped no-text model)")
    parser.add_argument("--json", type=Path, help="write every run here too")
    parser.add_argument("--on-faces-only", action="store_true", help="only the CLI's default, built on the faces")
    parser.add_argument("--face", choices=("top", "step"), default="top", help="the top face, or a step's level")
    args = parser.parse_args()
    settings = (True,) if args.on_faces_only else (False, True)
    rows = run(inputs(args.real, args.kicad), args.model, args.seeds, args.time_limit, settings, args.face)
    summary(rows)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
