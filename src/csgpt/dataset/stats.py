"""The dataset's statistics as a picture: parts by number of cells (the paper's Figure 4)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["write_cell_count_figure"]


def write_cell_count_figure(counts: dict[int, int], path: str | Path, title: str = "Parts by number of cells") -> None:
    """A bar chart of how many parts have each number of cells, written as PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cells = sorted(counts)
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=120)
    bars = ax.bar([str(c) for c in cells], [counts[c] for c in cells], color="#4477aa")
    ax.bar_label(bars, fontsize=8)
    ax.set_xlabel("cells per part")
    ax.set_ylabel("parts")
    ax.set_title(f"{title} ({sum(counts.values())} parts)")
    ax.spines[["top", "right"]].set_visible(False)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})  # no version stamp: the same counts give the same bytes
    plt.close(fig)
