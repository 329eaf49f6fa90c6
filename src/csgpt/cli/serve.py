"""``csgpt serve [--model DIR] [--edit-model DIR] [--port 8000] [--host 127.0.0.1]``.

The web page to complete parts on, and to edit them by an instruction.
"""

from __future__ import annotations

import argparse
from typing import Any

__all__ = ["add_parser"]


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "serve", help="a local web page: open a part, pick surfaces, complete it in 3D, or edit it by an instruction"
    )
    p.add_argument("--model", metavar="DIR", help="a model folder from `csgpt train` (default: the shipped model)")
    p.add_argument(
        "--edit-model",
        metavar="DIR",
        help="a `csgpt train` output trained on edit rows, for the page's Edit box (default: the shipped edit model)",
    )
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default: this machine only)")
    p.add_argument("--port", type=int, default=8000, help="port to listen on")
    p.add_argument("--lazy", action="store_true", help="load the models on the first completion and edit, not at start")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import uvicorn

    from csgpt.serve import create_app
    from csgpt.serve.completion import Completer
    from csgpt.serve.editing import Editor
    from csgpt.serve.page import STATIC, built

    if not 0 < args.port < 65536:
        raise SystemExit(f"csgpt: --port {args.port} is not a port (1..65535)")
    model: object | str | None = args.model
    if not args.lazy:  # a missing or broken model is reported now, not on the first completion
        completer = Completer(args.model)
        print(f"csgpt serve: loading {completer.source} ...", flush=True)
        model = completer.load()
    edit_model: object | str | None = args.edit_model
    editor = Editor(args.edit_model)
    if not editor.available:
        if args.edit_model is not None:
            raise SystemExit(f"csgpt: --edit-model {args.edit_model} is not a folder: give a `csgpt train` output")
        print(f"csgpt serve: no edit model in {editor.source}: the Edit box is off (give one with --edit-model DIR)")
    elif not args.lazy:
        print(f"csgpt serve: loading the edit model {editor.source} ...", flush=True)
        edit_model = editor.load()
    if not built():
        print(f"csgpt serve: the page is not built in {STATIC}: run `make web` (the API works meanwhile)")
    if args.host not in ("127.0.0.1", "localhost", "::1"):
        print(f"csgpt serve: listening on {args.host}: other machines can reach this server")
    app = create_app(model, edit_model=edit_model)
    print(f"csgpt serve: open http://{'localhost' if args.host in ('127.0.0.1', '::1') else args.host}:{args.port}/")
    uvicorn.run(app, host=args.host, port=args.port, log_level="warning")
    return 0
