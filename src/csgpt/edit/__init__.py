"""Editing a whole part by an instruction, checked as a completion is: see :mod:`csgpt.edit.edit`."""

from csgpt.edit.checks import EDIT_CHECKS, EditScore, EditVerdict, judge_edit, score_edit
from csgpt.edit.edit import EditCandidate, EditResult, default_edit_model_dir, edit

__all__ = [
    "EDIT_CHECKS",
    "EditCandidate",
    "EditResult",
    "EditScore",
    "EditVerdict",
    "default_edit_model_dir",
    "edit",
    "judge_edit",
    "score_edit",
]
