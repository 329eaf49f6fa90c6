"""``csgpt serve``: a local web page to open a part, pick the surfaces to build on, and complete it.

:func:`create_app` makes the FastAPI app (:mod:`csgpt.serve.app`); the page itself is built from
``web/`` by ``make web``. Importing this package is cheap; FastAPI loads with the app.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from csgpt.serve.app import ServeOptions, create_app

__all__ = ["ServeOptions", "create_app"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from csgpt.serve import app

        return getattr(app, name)
    raise AttributeError(name)
