"""Completion: a partial part, the surfaces to build on and a text, to a checked completion.

``complete(source, reuse, text, model)`` prompts a trained model exactly as in training
(:mod:`csgpt.train.prompts`), samples candidates under the script grammar
(:mod:`csgpt.complete.grammar`), grown cell by cell with each cell checked as it is written
(:mod:`csgpt.complete.stepwise`), checks each candidate exactly (:mod:`csgpt.complete.verdict`)
and returns the most likely one that passes, within the time limit of its
:class:`~csgpt.complete.settings.DecodingConfig` (:mod:`csgpt.complete.budget`).
"""

from csgpt.complete.complete import Candidate, Completion, best_of, complete, read_input
from csgpt.complete.grammar import GrammarLimits, completion_grammar
from csgpt.complete.model import DEFAULT_MODELS, LoadedModel, default_model_dir, load_model
from csgpt.complete.outputs import completion_report, write_outputs
from csgpt.complete.settings import DecodingConfig
from csgpt.complete.verdict import CHECKS, Verdict, judge

__all__ = [
    "CHECKS",
    "DEFAULT_MODELS",
    "Candidate",
    "best_of",
    "Completion",
    "DecodingConfig",
    "GrammarLimits",
    "LoadedModel",
    "Verdict",
    "complete",
    "completion_grammar",
    "completion_report",
    "default_model_dir",
    "judge",
    "load_model",
    "read_input",
    "write_outputs",
]
