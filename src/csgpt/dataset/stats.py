"""The dataset's statistics as pictures: parts by number of cells (the paper's Figure 4), overall and by source."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

__all__ = ["write_cell_count_figure", "write_source_cell_count_figure"]

COLOURS = ("#4477aa", "#ee6677", "#228833", "#ccbb44", "#66ccee", "#aa3377", "#bbbbbb")


def write_cell_count_figure(counts: dict[int, int], path: str | Path, title: str = "Parts by number of cells") -> None:
    """A bar chart of how many parts have each number of cells, written as PNG."""
    write_source_cell_count_figure({"": counts}, path, title)


def write_source_cell_count_figure(
    counts: Mapping[str, Mapping[int, int]], path: str | Path, title: str = "Parts by number of cells"
) -> None:
    """Bars of how many parts have each number of cells, one colour per source stacked, written as PNG.

    Args:
        counts: per source, parts by number of cells (keys may be strings, as JSON gives them back);
            a single source named ``""`` draws plain bars without a legend.
        path: the PNG file.
        title: the title, followed by the number of parts.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = {name: {int(k): v for k, v in c.items()} for name, c in counts.items()}
    cells = sorted({k for c in series.values() for k in c})
    fig, ax = plt.subplots(figsize=(max(6.0, 0.22 * len(cells) + 2), 3.5), dpi=120)
    bottom = [0] * len(cells)
    labels = [str(c) for c in cells]
    for k, (name, c) in enumerate(series.items()):
        heights = [c.get(n, 0) for n in cells]
        label = f"{name} ({sum(heights)})" if name else None
        ax.bar(labels, heights, bottom=bottom, color=COLOURS[k % len(COLOURS)], label=label)
        bottom = [b + h for b, h in zip(bottom, heights)]
    if cells and len(cells) <= 30:
        for x, total in enumerate(bottom):
            ax.text(x, total, str(total), ha="center", va="bottom", fontsize=7)
    if not cells:
        ax.text(0.5, 0.5, "no parts", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("cells per part")
    ax.set_ylabel("parts")
    ax.set_title(f"{title} ({sum(bottom)} parts)")
    if any(series) and cells:
        ax.legend(fontsize=8, frameon=False)
    ax.spines[["top", "right"]].set_visible(False)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})  # no version stamp: the same counts give the same bytes
    plt.close(fig)
