"""Table 1, Figures 5 and 6 and Table 3 from a small list of records whose answers are known."""

import pytest

from csgpt.evaluate import BOOLEAN_METRICS, summarize


def record(truth, given, generated, same=False, iou=None, rejected=0, model="no_text", **booleans):
    """A record as pair_metrics writes it (and the driver tags it); ``generated=None``: it did not read."""
    read = generated is not None
    r = dict.fromkeys(BOOLEAN_METRICS, False)
    r.update(syntax=read, same_structure=same, **booleans)
    r.update(
        truth_cells=truth,
        input_cells=given,
        generated_cells=generated,
        iou=iou,
        bounded_nonempty_cells=generated or 0,
        cells_bounded_nonempty=1.0 if read else None,
        rejected=rejected,
        model=model,
        text_following=None,
    )
    return r


RECORDS = [
    record(1, 1, 1, same=True, iou=1.0, connected=True),
    record(1, 2, 2, iou=0.5, connected=True, rejected=2),
    record(2, 1, None, rejected=3),
    record(2, 1, 2, same=True, iou=None, connected=None),  # geometry unknown (no CAD kernel)
]


def test_table1_means():
    summary = summarize(RECORDS)
    t = summary["table1"]
    assert summary["model"] == "no_text" and t["pairs"] == 4
    assert t["syntax"] == 0.75 and t["same_structure"] == 0.5 and t["same_parameters"] == 0.0
    assert t["connected"] == pytest.approx(2 / 3) and summary["defined"]["connected"] == 3
    assert t["iou"] == 0.75 and t["iou_pairs"] == 2 and t["iou_zero_filled"] == 0.375
    assert t["cells_bounded_nonempty"] == 1.0
    assert (t["rejected_total"], t["rejected_mean"]) == (5, 1.25)
    assert t["text_following"] is None and t["text_following_pairs"] == 0


def test_figure5_rows_are_truth_counts_normalised():
    f5 = summarize(RECORDS)["figure5"]
    assert f5["truth_cells"] == [1, 2] and f5["generated_cells"] == [1, 2]
    assert f5["counts"] == [[1, 1], [0, 1]]
    assert f5["shares"] == [[0.5, 0.5], [0.0, 1.0]]
    assert f5["row_pairs"] == [2, 1] and f5["unread"] == 1
    wide = summarize([record(1, 1, 3)])["figure5"]
    assert wide["generated_cells"] == [1, 2, 3] and wide["shares"] == [[0.0, 0.0, 1.0]]


def test_figure6_is_same_structure_by_input_and_truth_cells():
    f6 = summarize(RECORDS)["figure6"]
    assert f6["input_cells"] == [1, 2] and f6["truth_cells"] == [1, 2]
    assert f6["pairs"] == [[1, 2], [1, 0]]
    assert f6["same_structure"] == [[1, 1], [0, 0]]
    assert f6["shares"] == [[1.0, 0.5], [0.0, None]]


def test_table3_has_a_row_per_model_and_table1_one_model():
    text = [record(1, 1, 1, same=True, model="text"), record(3, 1, 3, same=True, model="text")]
    with pytest.raises(ValueError, match="2 models"):
        summarize(RECORDS + text)
    with pytest.raises(ValueError, match="no record is of model 'other'"):
        summarize(RECORDS, model="other")
    summary = summarize(RECORDS + text, model="text")
    assert summary["table1"]["pairs"] == 2 and summary["table1"]["same_structure"] == 1.0
    t3 = summary["table3"]
    assert t3["truth_cells"] == [1, 2, 3]
    assert t3["models"]["no_text"] == {"pairs": [2, 2, 0], "same_structure": [1, 1, 0], "shares": [0.5, 0.5, None]}
    assert t3["models"]["text"] == {"pairs": [1, 0, 1], "same_structure": [1, 0, 1], "shares": [1.0, None, 1.0]}


def test_no_records():
    summary = summarize([])
    assert summary["table1"]["pairs"] == 0 and summary["table1"]["syntax"] is None
    assert summary["figure5"]["counts"] == [] and summary["figure6"]["pairs"] == []


def sourced(source, kind, **kwargs):
    return {**record(**kwargs), "source": source, "source_kind": kind}


def test_table1_by_source_puts_the_real_split_beside_the_synthetic_one():
    records = [
        sourced("synthetic", "synthetic", truth=1, given=1, generated=1, same=True, iou=1.0, connected=True),
        sourced("synthetic", "synthetic", truth=1, given=1, generated=1, iou=0.5, connected=True),
        sourced("mfcad", "real", truth=2, given=1, generated=None),
        sourced("abc", "real", truth=2, given=3, generated=2, same=True, connected=False),
    ]
    groups = summarize(records)["by_source"]
    assert list(groups) == ["abc", "mfcad", "synthetic", "real", "all"]
    assert {k: g["table1"]["pairs"] for k, g in groups.items()} == {"abc": 1, "mfcad": 1, "synthetic": 2, "real": 2,
                                                                    "all": 4}  # fmt: skip
    assert groups["synthetic"]["table1"]["same_structure"] == 0.5 and groups["real"]["table1"]["syntax"] == 0.5
    assert groups["real"]["table1"]["connected"] == 0.0 and groups["synthetic"]["table1"]["iou"] == 0.75
    assert groups["all"]["table1"] == summarize(records)["table1"]
    assert groups["abc"]["kind"] == "real" and groups["synthetic"]["kind"] == "synthetic"
    # One source alone: no group beside it; records that do not name their source: no table.
    assert list(summarize(records[:2])["by_source"]) == ["synthetic"]
    assert summarize(RECORDS)["by_source"] == {}


def test_seconds_per_pair_median_p95_and_max_by_nearest_rank():
    records = [{**record(1, 1, 1), "seconds": s} for s in [5.0, 1.0, 3.0, 2.0, 4.0, 60.0, 6.0, 7.0, 8.0, 9.0]]
    t = summarize(records)["table1"]
    assert (t["seconds_p50"], t["seconds_p95"], t["seconds_max"]) == (5.0, 60.0, 60.0)
    assert summarize([record(1, 1, 1)])["table1"]["seconds_p50"] is None  # no seconds recorded
