"""A grid of renders of sub-parts drawn at random from a dataset (``python -m csgpt.dataset.gallery``).

Each tile is one sub-part (or part) whole, every cell in its own colour, four views as
``csgpt render`` draws them; the sub-parts are drawn with the seed from the sources asked for.
"""

from __future__ import annotations

import argparse
import json
import random
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from csgpt.dataset.shards import iter_rows
from csgpt.errors import CsgptError
from csgpt.render import RenderOptions, render, write_png
from csgpt.script import read_script

__all__ = ["write_gallery"]

GUTTER = 12
"""White pixels between tiles."""


def write_gallery(
    data_dir: str | Path, out: str | Path, count: int = 12, columns: int = 4, seed: int = 0,
    sources: Sequence[str] | None = None, size: int = 120,
) -> list[str]:  # fmt: skip
    """Render ``count`` sub-parts of the dataset, drawn with ``seed``, into one PNG; their names.

    Raises:
        CsgptError: the dataset has no sub-part of the sources asked for.
    """

    folder = Path(data_dir)
    units = json.loads((folder / "dataset.json").read_text())["parts"]
    chosen = [u for u in units if u.get("subpart") and (sources is None or u["source"] in sources)]
    if not chosen:
        raise CsgptError(f"{folder}: no sub-part of {', '.join(sources or ['any source'])} in dataset.json")
    picked = random.Random(seed).sample(chosen, min(count, len(chosen)))
    wanted = {(u["source"], u["part_id"], u["subpart"]): None for u in picked}
    found: dict[tuple[str, str, str], str] = {}
    for split in ("train", "test"):
        for row in iter_rows(folder, split):
            key = (row["source"], row["part_id"], row["subpart"])
            if key in wanted and key not in found:
                found[key] = row["input"] + row["output"]
    tiles = []
    for key in wanted:
        cells = read_script(found[key]).cells
        tiles.append(render([], cells, RenderOptions(size=size, color_cells=True)))
    rows = -(-len(tiles) // columns)
    side = tiles[0].shape[0] + GUTTER
    sheet = np.full((rows * side + GUTTER, columns * side + GUTTER, 3), 255, dtype=np.uint8)
    for k, tile in enumerate(tiles):
        i, j = divmod(k, columns)
        y, x = i * side + GUTTER, j * side + GUTTER
        sheet[y : y + tile.shape[0], x : x + tile.shape[1]] = tile
    write_png(sheet, out)
    return [f"{s}/{p}~{sub}" for s, p, sub in wanted]


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("data", help="a dataset folder built with sub-parts (csgpt dataset --subparts N)")
    parser.add_argument("-o", "--output", required=True, help="the PNG to write")
    parser.add_argument("--count", type=int, default=12, help="sub-parts to draw")
    parser.add_argument("--columns", type=int, default=4, help="tiles per row")
    parser.add_argument("--seed", type=int, default=0, help="seed of the draw")
    parser.add_argument("--sources", help="comma-separated source names (default: every source)")
    parser.add_argument("--size", type=int, default=120, help="pixels on a side of each view")
    args = parser.parse_args(argv)
    names = write_gallery(args.data, args.output, args.count, args.columns, args.seed,
                          args.sources.split(",") if args.sources else None, args.size)  # fmt: skip
    print(f"wrote {args.output}: " + ", ".join(names))


if __name__ == "__main__":
    main()
