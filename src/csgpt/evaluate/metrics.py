"""The paper's metrics (Table 1) for one completion against its ground truth, plus volumetric IoU.

For an input I, its ground truth G and a completion:

- ``syntax``: the completion reads with :func:`~csgpt.script.reader.read_completion` after I
  (the whitelisted constructs only, and every surface it refers to defined in I or before use);
- ``connected``: the cells of I and of the completion form one piece (joined by contact
  patches of positive area, or by overlaps), :attr:`~csgpt.csg.checks.PartCheck.connected`;
- ``no_overlap``: no two cells of I and the completion share positive volume;
- ``syntax_logic``: the three together (the paper's headline);
- ``surfaces_used``: every surface on I's ``# reuse:`` line is a surface of a completion cell
  (by value: a new surface equal to a reuse surface counts);
- ``same_cell_count``: as many cells as G;
- ``same_structure`` and ``same_parameters``: see :mod:`csgpt.evaluate.structure`
  (parameters within :data:`~csgpt.evaluate.structure.PARAMETER_TOLERANCE`);
- ``iou``: see :mod:`csgpt.evaluate.iou`;
- ``cells_bounded_nonempty``: the share of the completion's cells that are bounded and have
  positive volume (``bounded_nonempty_cells`` counts them, for pooling over pairs).

A completion that does not read has every boolean ``False``, ``iou`` and the cell share ``None``,
``generated_cells`` ``None`` and the reader's message in ``error``. Cells with general planes
are checked on the CAD kernel (:func:`csgpt.cad.checks.check_cells`); where the kernel is not
installed or fails, the geometric booleans are ``None`` and ``notes`` says why.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from csgpt.annotate.following import text_following_cells
from csgpt.cad.checks import check_cells
from csgpt.csg import tolerances
from csgpt.csg.cells import Cell
from csgpt.csg.checks import PartCheck, check_part
from csgpt.errors import CsgptError, ScriptError
from csgpt.evaluate.iou import iou
from csgpt.evaluate.structure import completion_form, same_parameters, same_structure
from csgpt.script.model import Script
from csgpt.script.reader import read_completion, read_script
from csgpt.script.reuse import unused_surfaces

__all__ = ["BOOLEAN_METRICS", "check_geometry", "pair_metrics"]

BOOLEAN_METRICS = (
    "syntax",
    "connected",
    "no_overlap",
    "syntax_logic",
    "surfaces_used",
    "same_cell_count",
    "same_structure",
    "same_parameters",
)
"""The metrics that are true or false for each pair, in the paper's Table 1 order."""


def check_geometry(cells: Sequence[Cell]) -> tuple[PartCheck | None, str, str]:
    """The checks of a part: by the core when it handles every surface, else by the CAD kernel.

    Returns:
        The checks (``None`` when they cannot be made), ``core`` or ``kernel``, and why there are
        none (empty when there are).
    """
    if all(c.core_supported for c in cells):
        return check_part(cells), "core", ""
    try:
        return check_cells(cells), "kernel", ""
    except ImportError as e:
        return None, "kernel", f"general cylinders need the CAD kernel (pip install 'csgpt[cad]'): {e}"
    except CsgptError as e:
        return None, "kernel", f"the CAD kernel cannot check these cells: {e}"
    except Exception as e:  # the kernel's own failures on odd untrusted geometry
        return None, "kernel", f"the CAD kernel failed on these cells: {type(e).__name__}: {e}"


def _unread(context: Script, truth: Script, error: str) -> dict[str, Any]:
    """The record of a completion that does not read (and the start of one that does)."""
    record: dict[str, Any] = dict.fromkeys(BOOLEAN_METRICS, False)
    record.update(
        iou=None,
        cells_bounded_nonempty=None,
        bounded_nonempty_cells=0,
        generated_cells=None,
        truth_cells=len(truth.cells),
        input_cells=len(context.cells),
        checked_by=None,
        error=error,
        notes=[],
    )
    return record


def pair_metrics(
    input_script: str,
    truth: str,
    generated: str | None,
    *,
    text: str | None = None,
    with_iou: bool = True,
) -> dict[str, Any]:
    """Every metric of one completion against its ground truth, as plain JSON-able values.

    Args:
        input_script: the full input script (header, ``import openmc``, surfaces and cells).
        truth: the ground-truth completion, continuing the input's numbering.
        generated: the model's completion (untrusted text), or ``None`` when it produced none.
        text: what the completion should be (for text models); by default the input's ``# text:``
            line. When there is one, ``text_following`` holds :func:`~csgpt.annotate.following.text_following`'s
            result, else ``None``.
        with_iou: whether to compute ``iou`` (the costliest metric); ``None`` when not.

    Returns:
        The booleans of :data:`BOOLEAN_METRICS`; ``iou``; ``cells_bounded_nonempty`` and
        ``bounded_nonempty_cells``; ``generated_cells``, ``truth_cells``, ``input_cells``;
        ``checked_by`` (``core`` or ``kernel``); ``error`` (why the completion does not read,
        else ``None``); ``notes`` (why a metric is ``None``); ``text_following``.

    Raises:
        ScriptError: the input script or the ground truth does not read (the data is broken;
            a bad completion is reported in ``error``, never raised).
    """
    context = read_script(input_script, "<input>")
    truth_script = read_completion(truth, context, "<truth>")
    text = context.text if text is None else text
    completion: Script | None = None
    if generated is None:
        record = _unread(context, truth_script, "no completion")
    else:
        try:
            completion = read_completion(generated, context)
        except ScriptError as e:
            record = _unread(context, truth_script, str(e))
        else:
            record = _measure(context, truth_script, completion, with_iou)
    record["text_following"] = None
    if text is not None:
        cells = None if completion is None else completion.cells
        record["text_following"] = text_following_cells(context.cells, cells, text, error=record["error"] or "")
    return record


def _measure(context: Script, truth: Script, completion: Script, with_iou: bool) -> dict[str, Any]:
    record = _unread(context, truth, "")
    record.update(syntax=True, error=None, generated_cells=len(completion.cells))
    notes: list[str] = record["notes"]
    record["surfaces_used"] = not unused_surfaces(completion.cells, context.reuse)
    record["same_cell_count"] = len(completion.cells) == len(truth.cells)
    ours = completion_form(completion.cells, context.names, len(context.cells))
    theirs = completion_form(truth.cells, context.names, len(context.cells))
    record["same_structure"] = same_structure(ours, theirs)
    record["same_parameters"] = same_parameters(ours, theirs)

    check, by, reason = check_geometry((*context.cells, *completion.cells))
    record["checked_by"] = by
    if check is None:
        notes.append(reason)
        record.update(connected=None, no_overlap=None, syntax_logic=None)
    else:
        record["connected"] = check.connected
        record["no_overlap"] = check.overlap_free
        record["syntax_logic"] = check.connected and check.overlap_free
        first = len(context.cells)
        good = sum(
            b and v > tolerances.VOLUME for b, v in zip(check.bounded[first:], check.volumes[first:], strict=True)
        )
        record["bounded_nonempty_cells"] = good
        record["cells_bounded_nonempty"] = good / len(completion.cells)

    if with_iou:
        result = iou(completion.cells, truth.cells)
        record["iou"] = result.value
        if result.reason:
            notes.append(f"iou: {result.reason}")
    else:
        notes.append("iou: not computed")
    return record
