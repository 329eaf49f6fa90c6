"""The real STEP sources of the corpus, each converted into a folder of its own.

A source is a folder of STEP files that nobody here made (MFCAD's and ABC's parts beside the
repository, KiCad's component models from Debian). :func:`build_source` runs
:func:`csgpt.convert.runner.convert_all` over it into ``<out>/`` (the parts and
``manifest.jsonl``) and writes ``<out>/source.json`` first: the source's name, where its files
are, their licence and the conversion options. A stopped build started again resumes from the
manifest; one started with other options or another source is refused, so that one folder never
mixes two settings.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from csgpt.convert.convert import ConvertOptions, Surfaces
from csgpt.convert.runner import ConvertSummary, convert_all, step_files
from csgpt.errors import CsgptError

__all__ = ["REAL_SOURCES", "SOURCE_FILE", "RealSource", "build_source"]

SOURCE_FILE = "source.json"


@dataclass(frozen=True)
class RealSource:
    """A real STEP source.

    Attributes:
        name: the source's name, and its folder's under the build's output.
        folder: where its STEP files are, by default.
        licence: the files' licence, as the corpus must carry it.
        install: what to run where the folder is absent.
        options: how its files are converted (its parts have more cells than the paper's 10, for sub-parts).
    """

    name: str
    folder: str
    licence: str
    install: str
    options: ConvertOptions = ConvertOptions(max_cells=100)


REAL_SOURCES: dict[str, RealSource] = {
    "mfcad": RealSource(
        "mfcad",
        "../shared/data/mfcad-aligned",
        "MIT licence, Copyright (c) 2020 hducg (MFCAD dataset, github hducg/MFCAD)",
        "the folder sits beside the repository (../shared/data); it is not downloadable here",
    ),
    "abc-large": RealSource(
        "abc-large",
        "../shared/data/abc-aligned-large",
        "ABC dataset terms of use (Koch et al., CVPR 2019); copyright stays with the parts' creators",
        "the folder sits beside the repository (../shared/data); it is not downloadable here",
    ),
    "kicad": RealSource(
        "kicad",
        "/usr/share/kicad/3dmodels",
        "CC-BY-SA 4.0 with the KiCad library exception (KiCad 3D models, Debian kicad-packages3d 6.0.10); "
        "603 of its 6,227 STEP files are GPL-3+ instead (Debian's copyright file)",
        "make kicad",
    ),
}
"""The real sources, by name; their licences are also those of :data:`csgpt.dataset.sources.KNOWN_SOURCES`."""


def _description(source: RealSource, folder: Path, options: ConvertOptions, files: int, sample: str) -> dict[str, Any]:
    return {
        "source": source.name,
        "folder": str(folder.resolve()),
        "licence": source.licence,
        "options": asdict(options),
        "files": files,
        "sample": sample,
    }


def build_source(
    source: RealSource,
    out: str | Path,
    folder: str | Path | None = None,
    surfaces: Surfaces | None = None,
    files: Sequence[Path] | None = None,
    sample: str = "",
    workers: int = 2,
    progress: bool = True,
) -> ConvertSummary:
    """Convert a real source's STEP files into ``out`` (resuming a stopped build there).

    Args:
        source: the source.
        out: its folder of parts.
        folder: where its STEP files are (default: ``source.folder``).
        surfaces: the surface filter (default: the source's).
        files: only these of its files (a sample), instead of all of them.
        sample: how the sample was drawn, for ``source.json``.
        workers: worker processes.
        progress: show a progress bar.

    Raises:
        CsgptError: the folder is absent (with what installs it), or ``out`` holds a build of
            another source, folder, options or sample.
    """
    where = Path(folder or source.folder)
    if not where.is_dir():
        raise CsgptError(f"{where}: the STEP files of {source.name} are absent ({source.install})")
    options = source.options if surfaces is None else replace(source.options, surfaces=surfaces)
    inputs = list(files) if files is not None else step_files([where])
    wanted = _description(source, where, options, len(inputs), sample)
    target = Path(out)
    described = target / SOURCE_FILE
    if described.exists():
        found = json.loads(described.read_text(encoding="utf-8"))
        changed = sorted(k for k in wanted if k not in ("licence", "files") and found.get(k) != wanted[k])
        if changed:
            raise CsgptError(
                f"{described}: a build of other {', '.join(changed)} ({found.get(changed[0])!r}, not "
                f"{wanted[changed[0]]!r}); give another output folder, or remove this one to start again"
            )
    target.mkdir(parents=True, exist_ok=True)
    described.write_text(json.dumps(wanted, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    return convert_all(inputs, target, options, workers=workers, progress=progress)
