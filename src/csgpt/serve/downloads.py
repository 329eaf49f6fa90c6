"""Files to download: a completed part as a script, a STEP solid or an STL mesh.

Each file is written into a fresh temporary folder of the server's own and streamed from
there; the folder goes once the response is sent. The only thing a request chooses is the
format, from :data:`FORMATS`; the file's name is made here.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from csgpt.cad.tessellate import default_tolerance
from csgpt.csg.cells import Cell
from csgpt.errors import CsgptError
from csgpt.serve.mesh import KERNEL_LOCK

__all__ = ["FORMATS", "Download", "write_download"]

FORMATS = {
    "script": (".py", "text/x-python; charset=utf-8"),
    "step": (".step", "application/step"),
    "stl": (".stl", "model/stl"),
}
"""Each downloadable format: its file suffix and media type."""


@dataclass(frozen=True)
class Download:
    """A file written for one response.

    Attributes:
        path: where it lies (inside ``folder``).
        folder: the temporary folder to remove once it is sent.
        filename: the name the browser saves it under.
        media_type: its media type.
    """

    path: Path
    folder: Path
    filename: str
    media_type: str

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


def write_download(fmt: str, stem: str, script: str, cells: Sequence[Cell]) -> Download:
    """Write the part in ``fmt`` (``script``, ``step`` or ``stl``) into a new temporary folder.

    Args:
        fmt: the format, a key of :data:`FORMATS`.
        stem: the file name without suffix (letters, digits, ``._-``; made by the server).
        script: the part's full script (written as it is for ``script``).
        cells: the part's cells (made into a solid for ``step`` and ``stl``).

    Raises:
        CsgptError: an unknown format, or the kernel could not write the file.
    """
    from csgpt.cad.export import write_step, write_stl

    if fmt not in FORMATS:
        raise CsgptError(f"no download format {fmt!r}; use one of {', '.join(FORMATS)}")
    suffix, media_type = FORMATS[fmt]
    folder = Path(tempfile.mkdtemp(prefix="csgpt-download-"))
    path = folder / f"part{suffix}"
    try:
        if fmt == "script":
            path.write_text(script, encoding="utf-8")
        else:
            with KERNEL_LOCK:
                if fmt == "step":
                    write_step(cells, path)
                else:
                    write_stl(cells, path, default_tolerance(cells))
    except BaseException:
        shutil.rmtree(folder, ignore_errors=True)
        raise
    return Download(path, folder, f"{stem}{suffix}", media_type)
