"""The report, the figures and the ablation table as files."""

import csv
import json

import pytest

from csgpt.evaluate import pair_metrics, summarize, write_ablation, write_figures, write_report
from csgpt.examples import EXAMPLES
from csgpt.script.writer import write_pair

pytest.importorskip("matplotlib")

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def summary():
    plate, boss = EXAMPLES["boss_plate"]().cells
    given, truth = write_pair([plate], [boss])
    cells = EXAMPLES["pillar_block"]().cells
    given2, truth2 = write_pair(cells[:7], cells[7:])
    records = [
        pair_metrics(given, truth, truth),
        pair_metrics(given, truth, "oops("),
        pair_metrics(given2, truth2, truth2),
    ]
    for r, rejected in zip(records, (0, 4, 1)):
        r["rejected"] = rejected
    return summarize(records)


def test_figures_are_images_and_tables(summary, tmp_path):
    import matplotlib.image

    written = write_figures(summary, tmp_path)
    assert [p.name for p in written] == [
        "figure5_cell_counts.png",
        "figure5_cell_counts.csv",
        "figure6_same_structure.png",
        "figure6_same_structure.csv",
    ]
    for png in written[::2]:
        assert png.read_bytes()[:8] == PNG_MAGIC
        height, width, _ = matplotlib.image.imread(png).shape
        assert height > 200 and width > 200
    rows = list(csv.DictReader(written[1].open()))
    assert len(rows) == 3 * 3  # truth cells 1..3 by generated cells 1..3
    assert {"truth_cells": "1", "generated_cells": "1", "pairs": "1", "share": "1.0"} in rows
    assert {"truth_cells": "2", "generated_cells": "2", "pairs": "0", "share": ""} in rows
    rows = list(csv.DictReader(written[3].open()))
    assert {"input_cells": "7", "truth_cells": "3", "pairs": "1", "same_structure": "1", "share": "1.0"} in rows


def test_empty_figures_are_still_written(tmp_path):
    written = write_figures(summarize([]), tmp_path)
    assert all(p.stat().st_size > 0 for p in written)


def test_report_has_every_table_the_identity_and_the_figures(summary, tmp_path):
    identity = {"model": "runs/order", "card": {"name": "csgpt-9m", "sha256": "ab12"}, "split": "test", "wall_s": 12.5}
    report = write_report(summary, tmp_path, identity)
    text = report.read_text()
    assert "![Figure 5](figure5_cell_counts.png)" in text and "![Figure 6](figure6_same_structure.png)" in text
    assert (tmp_path / "figure5_cell_counts.png").read_bytes()[:8] == PNG_MAGIC
    assert "| **Correct syntax & logic** | 0.667 | 0.973 |" in text
    assert "| Same structure and parameters | 0.667 | 0.067 |" in text
    assert "| Candidates rejected (total / per pair) | 5 / 1.67 | — |" in text
    assert '{"name": "csgpt-9m", "sha256": "ab12"}' in text and "| split | test |" in text
    assert "| Paper, with text | 0.51 | 0.25 |" in text
    numbers = json.loads((tmp_path / "report.json").read_text())
    assert numbers["identity"] == identity
    assert numbers["summary"]["table1"]["syntax"] == pytest.approx(2 / 3)
    assert numbers["paper"]["table1"]["order"]["same_structure"] == 0.159


def test_ablation_puts_each_variant_beside_the_papers(summary, tmp_path):
    path = write_ablation({"order": summary, "none": summary}, tmp_path)
    lines = path.read_text().splitlines()
    header = "| Metric | none (this run) | none (paper) | order (this run) | order (paper) |"
    assert header in lines
    assert "| Correct syntax & logic | 0.667 | 0.965 | 0.667 | 0.973 |" in lines
    numbers = json.loads((tmp_path / "ablation.json").read_text())
    assert list(numbers["variants"]) == ["none", "order"] and numbers["paper"]["cut"]["syntax"] == 0.960


def test_report_puts_sources_side_by_side(tmp_path):
    plate, boss = EXAMPLES["boss_plate"]().cells
    given, truth = write_pair([plate], [boss])
    records = []
    for source, kind, generated in (("synthetic", "synthetic", truth), ("mfcad", "real", "oops("),
                                    ("abc", "real", truth)):  # fmt: skip
        r = pair_metrics(given, truth, generated)
        records.append({**r, "rejected": 0, "source": source, "source_kind": kind})
    text = write_report(summarize(records), tmp_path, {"model": "m"}).read_text()
    section = text.split("## Table 1 by source")[1].split("\n## ")[0]
    header = next(line for line in section.splitlines() if line.startswith("| Metric"))
    assert header == "| Metric | abc (real) | mfcad (real) | synthetic | real | all | Paper (order) |"
    syntax = next(line for line in section.splitlines() if line.startswith("| Correct syntax |"))
    assert syntax == "| Correct syntax | 1.000 | 0.000 | 1.000 | 0.500 | 0.667 | 1.000 |"
    assert "| Pairs | 1 | 1 | 1 | 2 | 3 | — |" in section
    assert json.loads((tmp_path / "report.json").read_text())["summary"]["by_source"]["real"]["table1"]["pairs"] == 2
    for r in records:  # records of an older dataset, whose rows name no source: no such section
        del r["source"], r["source_kind"]
    assert "## Table 1 by source" not in write_report(summarize(records), tmp_path / "old", {}).read_text()
