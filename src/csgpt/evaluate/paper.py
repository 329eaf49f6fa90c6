"""The paper's numbers that an evaluation is compared against.

All of them come from Mews et al., "Don't Mesh with Me" (CVPR 2025 workshop), the text in
``shared/paper/``: :data:`PAPER_TABLE1` from Table 1 ("Comparison of Model Performance", one
column per augmentation variant, DeepSeek-Coder-1.3B without text) and :data:`PAPER_TABLE3`
from Table 3 (same structure as the ground truth by its cell count, with and without text).
The paper's rows "Same Syntax, Diff. Params" and "Same Syntax, Same Params" are our
``same_structure`` and ``same_parameters``.
"""

from __future__ import annotations

__all__ = ["PAPER_BEST", "PAPER_METRICS", "PAPER_TABLE1", "PAPER_TABLE3", "PAPER_TRAINING"]

PAPER_METRICS: dict[str, str] = {
    "syntax": "Correct syntax",
    "connected": "All cells connected",
    "no_overlap": "No overlapping cells",
    "syntax_logic": "Correct syntax & logic",
    "surfaces_used": "All surfaces used",
    "same_cell_count": "Same number of cells",
    "same_structure": "Same structure (parameters may differ)",
    "same_parameters": "Same structure and parameters",
}
"""The boolean metrics of Table 1, in the paper's row order, with their row names."""

PAPER_TABLE1: dict[str, dict[str, float]] = {
    "none": {
        "syntax": 0.999,
        "connected": 0.977,
        "no_overlap": 0.989,
        "syntax_logic": 0.965,
        "surfaces_used": 0.741,
        "same_cell_count": 0.494,
        "same_structure": 0.105,
        "same_parameters": 0.050,
    },
    "cut": {
        "syntax": 0.960,
        "connected": 0.954,
        "no_overlap": 0.980,
        "syntax_logic": 0.895,
        "surfaces_used": 0.738,
        "same_cell_count": 0.439,
        "same_structure": 0.100,
        "same_parameters": 0.042,
    },
    "order": {
        "syntax": 1.0,
        "connected": 0.980,
        "no_overlap": 0.993,
        "syntax_logic": 0.973,
        "surfaces_used": 0.830,
        "same_cell_count": 0.580,
        "same_structure": 0.159,
        "same_parameters": 0.067,
    },
    "cut_order": {
        "syntax": 0.981,
        "connected": 0.966,
        "no_overlap": 0.979,
        "syntax_logic": 0.927,
        "surfaces_used": 0.822,
        "same_cell_count": 0.565,
        "same_structure": 0.167,
        "same_parameters": 0.064,
    },
}
"""Table 1 of the paper, by augmentation variant (the names of :data:`csgpt.dataset.orderings.VARIANTS`)."""

PAPER_TRAINING: dict[str, dict[str, float]] = {
    "none": {"pairs": 33_498, "hours": 2.2},
    "cut": {"pairs": 101_371, "hours": 6.5},
    "order": {"pairs": 140_571, "hours": 9.0},
    "cut_order": {"pairs": 550_787, "hours": 35.2},
}
"""Table 1's first rows: training pairs and training time (hours) of each variant."""

PAPER_BEST = "order"
"""The variant of the paper's best model (its headline numbers)."""

PAPER_TABLE3: dict[str, dict[int, float]] = {
    "no_text": {1: 0.45, 2: 0.22, 3: 0.14, 4: 0.06, 5: 0.02, 6: 0.01},
    "text": {1: 0.51, 2: 0.25, 3: 0.14, 4: 0.06, 5: 0.02, 6: 0.01},
}
"""Table 3 of the paper: share of completions with the ground truth's structure, by its cell count."""
