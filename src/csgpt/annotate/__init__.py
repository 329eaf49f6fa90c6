"""Text for the output of each pair: an offline note read off the cells, or a vision-language model.

:func:`csgpt.annotate.describe.describe` writes the offline note for one pair, and
:func:`csgpt.annotate.phrasings.phrase` the same note in a training or a held-out phrasing;
:func:`annotate_dataset` fills the text column of a dataset folder with either annotator;
:mod:`csgpt.annotate.following` reads a text back into the features it names and scores cells against it;
:class:`VlmClient` asks an OpenAI-compatible endpoint with the paper's prompt (:data:`PAPER_PROMPT`).
"""

from csgpt.annotate.annotate import AnnotateOptions, AnnotateReport, annotate_dataset
from csgpt.annotate.vlm import PAPER_PROMPT, VlmClient, VlmOptions

__all__ = ["PAPER_PROMPT", "AnnotateOptions", "AnnotateReport", "VlmClient", "VlmOptions", "annotate_dataset"]
