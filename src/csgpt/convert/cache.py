"""Parts converted on request, kept by the STEP file's content, so that a file is converted once.

``csgpt complete part.step`` without ``--reuse`` converts the part, then refuses and names its
faces; the run the user starts next, with a face, would convert it again (GEOUNED takes seconds
to minutes on a real part). The verified part script is kept under a key of the file's bytes,
the conversion options and csgpt's version; a file changed by one byte, or other options, is
converted anew. Only verified parts are kept: a rejection is not.

The folder is ``$CSGPT_CACHE``, else ``$XDG_CACHE_HOME/csgpt/converted``, else
``~/.cache/csgpt/converted``; ``CSGPT_CACHE=`` (empty) turns the cache off. A folder that cannot
be written is no error: the part is converted as if there were no cache.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
from pathlib import Path

from csgpt import __version__
from csgpt.convert.convert import ConvertOptions

__all__ = ["cache_folder", "cached_part", "keep_part"]


def cache_folder() -> Path | None:
    """Where converted parts are kept, or None when the cache is off (``CSGPT_CACHE`` empty)."""
    chosen = os.environ.get("CSGPT_CACHE")
    if chosen is not None:
        return Path(chosen) if chosen else None
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "csgpt" / "converted"


def _key(step: Path, options: ConvertOptions) -> str:
    digest = hashlib.sha256(step.read_bytes())
    digest.update(json.dumps(dataclasses.asdict(options), sort_keys=True).encode())
    digest.update(__version__.encode())
    return digest.hexdigest()


def cached_part(step: Path, options: ConvertOptions) -> Path | None:
    """The part script kept for this file and these options, or None (not kept, or the cache off)."""
    folder = cache_folder()
    if folder is None:
        return None
    try:
        kept = folder / f"{_key(step, options)}.py"
        return kept if kept.is_file() else None
    except OSError:  # the STEP file unreadable: the converter says why
        return None


def keep_part(step: Path, options: ConvertOptions, script: Path) -> None:
    """Keep the verified part script converted from ``step`` (written whole, or not at all)."""
    folder = cache_folder()
    if folder is None:
        return
    staged = None
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("wb", dir=folder, suffix=".tmp", delete=False) as f:
            staged = Path(f.name)
            f.write(script.read_bytes())
        os.replace(staged, folder / f"{_key(step, options)}.py")
    except OSError:  # a cache that cannot be written only costs the next conversion
        if staged is not None:
            staged.unlink(missing_ok=True)
