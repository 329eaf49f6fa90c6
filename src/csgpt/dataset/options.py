"""How the dataset builder builds pairs: the options of :func:`csgpt.dataset.build.build_dataset`, checked at once."""

from __future__ import annotations

from dataclasses import dataclass

from csgpt.dataset.orderings import VARIANTS, Variant
from csgpt.errors import CsgptError

__all__ = ["DatasetOptions"]


@dataclass(frozen=True)
class DatasetOptions:
    """How to build pairs.

    Attributes:
        variant: the paper's augmentation: none, cut, order or cut_order.
        max_orderings: most orderings per part (order variants), drawn with the seed beyond that.
        seed: the seed of every random choice.
        test_percent: share of parts (by hash of the part id) in the test split.
        shard_rows: rows per Parquet shard.
        workers: processes for the per-part work.
        subparts: sub-parts drawn from each part of more than ``subpart_max_cells`` cells, which
            then stands for the part (0: every part is used whole).
        subpart_min_cells: fewest cells of a sub-part.
        subpart_max_cells: most cells of a sub-part; parts of at most this many cells are used whole.
    """

    variant: Variant = "order"
    max_orderings: int = 24
    seed: int = 0
    test_percent: int = 10
    shard_rows: int = 50_000
    workers: int = 2
    subparts: int = 0
    subpart_min_cells: int = 2
    subpart_max_cells: int = 10

    def check(self) -> None:
        problems = []
        if self.variant not in VARIANTS:
            problems.append(f"variant must be one of {', '.join(VARIANTS)}, not {self.variant!r}")
        if self.max_orderings < 1:
            problems.append("max_orderings must be at least 1")
        if not 0 <= self.test_percent <= 100:
            problems.append("test_percent must be within 0..100")
        if self.shard_rows < 1:
            problems.append("shard_rows must be at least 1")
        if self.subparts < 0:
            problems.append("subparts must be at least 0")
        if not 2 <= self.subpart_min_cells <= self.subpart_max_cells:
            problems.append("sub-part cells must satisfy 2 <= subpart_min_cells <= subpart_max_cells")
        if problems:
            raise CsgptError("dataset options: " + "; ".join(problems))
