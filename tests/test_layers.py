"""The import contract: each package of csgpt imports only the packages of the layers below it.

The layers, lowest first; packages on one layer do not import each other. Every import counts,
at module top or inside a function, and under ``TYPE_CHECKING`` too: code that two packages
share lives in the lower one. A new package or top-level module needs a place here.
"""

from __future__ import annotations

import ast
from pathlib import Path

import csgpt

LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors",),
    ("csg",),  # cells, surfaces and the exact checks
    ("script", "examples", "crosscheck"),  # the script format; the built-in parts; the OpenMC bridge
    ("render",),  # pictures by ray casting, GLB files from meshes (numpy only)
    ("cad",),  # the CAD kernel: solids, the general part check, meshes, CAD files
    ("convert",),  # STEP files to scripts
    ("dataset", "synth", "annotate", "train"),  # corpora, synthetic parts, descriptions, the model
    ("complete",),  # completion with a trained model
    ("edit",),  # editing a whole part by an instruction, with the completion's search
    ("evaluate", "serve"),  # measuring completions and shipping models; the web app
    ("cli",),
    ("__main__",),
)

SOURCE = Path(csgpt.__file__).parent
LAYER_OF = {name: i for i, layer in enumerate(LAYERS) for name in layer}


def _package(path: Path, source: Path) -> str:
    """The first-level package (or top-level module) of csgpt that a file belongs to."""
    return path.relative_to(source).with_suffix("").parts[0]


def _imported(path: Path, source: Path, node: ast.Import | ast.ImportFrom) -> list[str]:
    """The first-level packages of csgpt an import statement names (the root itself left out)."""
    if isinstance(node, ast.Import):
        return [a.name.split(".")[1] for a in node.names if a.name.startswith("csgpt.")]
    if node.level:
        here = list(path.relative_to(source).parts[:-1])
        base = here[: len(here) - (node.level - 1)] if node.level > 1 else here
        module = [*base, *(node.module.split(".") if node.module else [])]
    elif node.module and node.module.split(".")[0] == "csgpt":
        module = node.module.split(".")[1:]
    else:
        return []
    if module:
        return [module[0]]
    return [a.name for a in node.names]  # from csgpt import <package>


def violations(source: Path = SOURCE) -> list[str]:
    """Every import in src/csgpt that reaches a package on its own layer or above, as file:line."""
    found = []
    for path in sorted(source.rglob("*.py")):
        mine = _package(path, source)
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if not isinstance(node, ast.Import | ast.ImportFrom):
                continue
            for target in _imported(path, source, node):
                if target == mine or target not in LAYER_OF or mine not in LAYER_OF:
                    continue
                if LAYER_OF[target] >= LAYER_OF[mine]:
                    found.append(
                        f"{path.relative_to(source.parent)}:{node.lineno}: {mine} (layer {LAYER_OF[mine]}) "
                        f"imports {target} (layer {LAYER_OF[target]}): {ast.unparse(node)}"
                    )
    return found


def test_every_package_has_a_layer():
    names = {_package(p, SOURCE) for p in SOURCE.rglob("*.py")} - {"__init__"}
    assert sorted(names - set(LAYER_OF)) == []


def test_packages_import_only_lower_layers():
    assert violations() == []


def test_the_contract_catches_an_upward_import(tmp_path):
    render = tmp_path / "csgpt" / "render"
    render.mkdir(parents=True)
    (render / "bad.py").write_text("def f():\n    from csgpt.cad.solids import cell_solid\n")
    (render / "rel.py").write_text("from ..dataset import canonical\n")
    (render / "fine.py").write_text("from csgpt.csg.cells import Cell\nfrom . import bad\n")
    assert [v.split(": ", 1)[0] for v in violations(tmp_path / "csgpt")] == [
        "csgpt/render/bad.py:2",
        "csgpt/render/rel.py:1",
    ]
