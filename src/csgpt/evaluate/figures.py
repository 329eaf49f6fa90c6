"""The paper's Figures 5 and 6 as PNG heatmaps, with the same numbers as CSV beside them."""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["FIGURE5", "FIGURE6", "write_figures"]

FIGURE5 = "figure5_cell_counts"
"""File stem of Figure 5: generated cell count against the ground truth's, rows normalised."""

FIGURE6 = "figure6_same_structure"
"""File stem of Figure 6: share with the ground truth's structure by input and ground-truth cell counts."""


def _heatmap(
    shares: Sequence[Sequence[float | None]],
    counts: Sequence[Sequence[int]],
    rows: Sequence[int],
    columns: Sequence[int],
    labels: tuple[str, str, str],
    path: Path,
) -> None:
    """A heatmap of shares in 0..1; each square with pairs shows its share and, in brackets, its count."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    values = np.array([[math.nan if v is None else v for v in row] for row in shares], dtype=float).reshape(
        len(rows), len(columns)
    )
    fig, ax = plt.subplots(figsize=(1.0 + 0.62 * max(len(columns), 3), 1.2 + 0.5 * max(len(rows), 3)), dpi=120)
    if values.size == 0:
        ax.text(0.5, 0.5, "no pairs", ha="center", va="center")
        ax.set_axis_off()
        ax.set_title(labels[2], fontsize=9)
        fig.savefig(path, metadata={"Software": None})
        plt.close(fig)
        return
    cmap = matplotlib.colormaps["Blues"].with_extremes(bad="#eeeeee")
    image = ax.imshow(np.ma.masked_invalid(values), cmap=cmap, vmin=0.0, vmax=1.0, origin="lower", aspect="auto")
    for i in range(len(rows)):
        for j in range(len(columns)):
            if math.isnan(values[i, j]) or not counts[i][j]:
                continue
            colour = "white" if values[i, j] > 0.6 else "black"
            label = f"{values[i, j]:.2f}\n({counts[i][j]})"
            ax.text(j, i, label, ha="center", va="center", fontsize=7, color=colour)
    ax.set_xticks(range(len(columns)), [str(c) for c in columns])
    ax.set_yticks(range(len(rows)), [str(r) for r in rows])
    ax.set_xlabel(labels[1])
    ax.set_ylabel(labels[0])
    ax.set_title(labels[2], fontsize=9)
    fig.colorbar(image, ax=ax, fraction=0.05, pad=0.03)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})  # no version stamp: the same numbers give the same bytes
    plt.close(fig)


def _write_csv(path: Path, header: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        writer.writerows(["" if v is None else v for v in row] for row in rows)


def write_figures(summary: dict[str, Any], out_dir: str | Path) -> list[Path]:
    """Figures 5 and 6 of a :func:`~csgpt.evaluate.summary.summarize` result, as PNG and CSV.

    The CSV files are long tables, one line per square: Figure 5's ``truth_cells,
    generated_cells, pairs, share`` (share of its row) and Figure 6's ``input_cells,
    truth_cells, pairs, same_structure, share``. A square without pairs is left blank (grey) in
    the PNG and has an empty share in the CSV.

    Returns:
        The files written, PNG then CSV for each figure.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    model = summary.get("model", "")
    f5, f6 = summary["figure5"], summary["figure6"]
    written: list[Path] = []

    png, table = out / f"{FIGURE5}.png", out / f"{FIGURE5}.csv"
    title = f"Figure 5 ({model}): generated cells by ground-truth cells, rows normalised"
    _heatmap(
        f5["shares"],
        f5["counts"],
        f5["truth_cells"],
        f5["generated_cells"],
        ("ground-truth cells", "generated cells", title),
        png,
    )
    _write_csv(
        table,
        ["truth_cells", "generated_cells", "pairs", "share"],
        [
            [t, g, f5["counts"][i][j], f5["shares"][i][j]]
            for i, t in enumerate(f5["truth_cells"])
            for j, g in enumerate(f5["generated_cells"])
        ],
    )
    written += [png, table]

    png, table = out / f"{FIGURE6}.png", out / f"{FIGURE6}.csv"
    title = f"Figure 6 ({model}): share with the ground truth's structure"
    _heatmap(
        f6["shares"],
        f6["pairs"],
        f6["input_cells"],
        f6["truth_cells"],
        ("input cells", "ground-truth cells", title),
        png,
    )
    _write_csv(
        table,
        ["input_cells", "truth_cells", "pairs", "same_structure", "share"],
        [
            [n, t, f6["pairs"][i][j], f6["same_structure"][i][j], f6["shares"][i][j]]
            for i, n in enumerate(f6["input_cells"])
            for j, t in enumerate(f6["truth_cells"])
        ],
    )
    written += [png, table]
    return written
