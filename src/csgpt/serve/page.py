"""The page's files: the bundle that ``make web`` builds from ``web/`` into ``static/`` beside this module.

Only the files named in :data:`ASSETS` are served, each read from a fixed name; a request path
never reaches the file system. When the bundle has not been built, the page says how to build it.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["ASSETS", "STATIC", "MISSING_PAGE", "asset", "built"]

STATIC = Path(__file__).resolve().parent / "static"
"""Where ``make web`` writes the bundle (git-ignored)."""

ASSETS = {
    "index.html": "text/html; charset=utf-8",
    "main.js": "text/javascript; charset=utf-8",
    "main.css": "text/css; charset=utf-8",
}
"""The bundle's files and their media types."""

MISSING_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>csgpt serve: page not built</title>
<style>body{font:16px/1.5 system-ui,sans-serif;max-width:40em;margin:4em auto;padding:0 1em}
code{background:#eee;padding:.1em .3em;border-radius:3px}</style></head>
<body><h1>The page has not been built</h1>
<p>The server runs, but the page's bundle is missing from <code>{static}</code>.</p>
<p>Build it in the repository with <code>make web</code> (it needs <code>npm</code>, and installs three.js
and esbuild from the npm registry into <code>web/node_modules</code>), then reload this page.</p>
<p>The API answers meanwhile: <a href="/api/health">/api/health</a>.</p></body></html>
"""


def built() -> bool:
    """Whether the bundle is there."""
    return all((STATIC / name).is_file() for name in ASSETS)


def asset(name: str) -> tuple[bytes, str] | None:
    """A file of the bundle and its media type, or ``None`` when it is not one (or not built)."""
    media_type = ASSETS.get(name)
    if media_type is None:
        return None
    path = STATIC / name  # name is one of ASSETS' keys, never the request's own text
    try:
        return path.read_bytes(), media_type
    except OSError:
        return None
