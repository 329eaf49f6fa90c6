"""Evaluation: the paper's metrics per completion, their tables and figures, and the report."""

from csgpt.annotate.following import read_text, text_following
from csgpt.evaluate.figures import write_figures
from csgpt.evaluate.iou import Iou, iou, union_volume
from csgpt.evaluate.metrics import BOOLEAN_METRICS, check_geometry, pair_metrics
from csgpt.evaluate.paper import PAPER_BEST, PAPER_METRICS, PAPER_TABLE1, PAPER_TABLE3
from csgpt.evaluate.report import ablation_table, write_ablation, write_report
from csgpt.evaluate.structure import PARAMETER_TOLERANCE, Form, completion_form, same_parameters, same_structure
from csgpt.evaluate.summary import summarize

__all__ = [
    "BOOLEAN_METRICS",
    "PAPER_BEST",
    "PAPER_METRICS",
    "PAPER_TABLE1",
    "PAPER_TABLE3",
    "PARAMETER_TOLERANCE",
    "Form",
    "Iou",
    "ablation_table",
    "check_geometry",
    "completion_form",
    "iou",
    "pair_metrics",
    "read_text",
    "same_parameters",
    "same_structure",
    "summarize",
    "text_following",
    "union_volume",
    "write_ablation",
    "write_figures",
    "write_report",
]
