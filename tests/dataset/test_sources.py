"""One dataset from several sources: weights, licences, the mix in dataset.json and in a model card."""

import json
import subprocess
import sys

import pytest

from csgpt.dataset.build import DatasetOptions, build_dataset, iter_rows
from csgpt.dataset.sources import KNOWN_SOURCES, Source, copies, parse_sources
from csgpt.errors import CsgptError
from csgpt.examples import EXAMPLES
from tests.dataset.test_build import stretched
from tests.helpers import write_parts_dir

pytest.importorskip("pyarrow")


@pytest.fixture
def two_sources(tmp_path):
    base = EXAMPLES["stud_plate"]().cells
    synthetic = write_parts_dir(tmp_path / "synthetic", {f"s{i:02d}": stretched(base, 1 + i / 50) for i in range(12)})
    real = write_parts_dir(tmp_path / "real", {f"r{i:02d}": stretched(base, 2 + i / 50) for i in range(12)})
    # A copy of a synthetic part among the real ones: the first source given keeps it.
    (real / "r99.py").write_text((synthetic / "s03.py").read_text())
    with (real / "manifest.jsonl").open("a") as f:
        f.write(json.dumps({"source": "r99.step", "part_id": "r99", "status": "converted"}) + "\n")
    return synthetic, real


def test_parse_sources_collects_every_problem():
    with pytest.raises(CsgptError) as e:
        parse_sources(["mine=a", "abc=b", "abc=c", "Bad=d", "real=e"], ["abc=-1", "nobody=2"], ["x=y"])
    message = str(e.value)
    for part in ("source 'mine' has no known licence: give it with --licence mine=TEXT", "'abc' is given twice",
                 "'Bad'", "'real' is reserved", "--weight abc=-1", "no source is named 'nobody'",
                 "no source is named 'x'"):  # fmt: skip
        assert part in message
    (plain,) = parse_sources(["some/dir"])
    assert plain.name == "parts" and plain.licence is None and plain.kind == "unknown"
    mine, mfcad = parse_sources(["mine=a", "mfcad=b"], ["mfcad=2.5"], ["mine=CC0"])
    assert (mine.licence, mine.kind, mine.weight) == ("CC0", "unknown", 1.0)
    assert (mfcad.licence, mfcad.kind, mfcad.weight) == (KNOWN_SOURCES["mfcad"].licence, "real", 2.5)


def test_copies_follow_the_weight():
    assert [copies(w, 0, "k") for w in (0.0, 1.0, 3.0)] == [0, 1, 3]
    drawn = [copies(1.25, 0, f"row{i}") for i in range(4000)]
    assert set(drawn) == {1, 2} and 0.22 < drawn.count(2) / 4000 < 0.28
    assert drawn == [copies(1.25, 0, f"row{i}") for i in range(4000)]


def test_mixed_sources_weights_and_licences(two_sources, tmp_path):
    synthetic, real = two_sources
    sources = parse_sources([f"synthetic={synthetic}", f"abc={real}"], ["abc=2"])
    options = DatasetOptions(variant="order", max_orderings=2, test_percent=30, workers=1)
    summary = build_dataset(sources, tmp_path / "data", options, progress=False)
    single = build_dataset([Source("abc", real, 1.0, "x", "real")], tmp_path / "abc-alone", options, progress=False)
    manifest = json.loads((tmp_path / "data" / "dataset.json").read_text())
    assert [s["name"] for s in manifest["sources"]] == ["synthetic", "abc"]
    assert manifest["sources"][1]["licence"] == KNOWN_SOURCES["abc"].licence
    assert manifest["sources"][1]["kind"] == "real" and manifest["sources"][1]["weight"] == 2.0
    original = {"source": "synthetic", "part_id": "s03", "subpart": ""}
    assert manifest["duplicates"] == [{"source": "abc", "part_id": "r99", "subpart": "", "duplicate_of": original}]
    per = summary.sources
    assert per["synthetic"]["parts"] == 12 and per["abc"]["parts"] == 12
    assert per["abc"]["train_rows"] == 2 * per["abc"]["pairs"]["train"] > 0
    assert per["synthetic"]["train_rows"] == per["synthetic"]["pairs"]["train"]
    assert summary.rows["train"] == per["abc"]["train_rows"] + per["synthetic"]["train_rows"]
    test_rows = list(iter_rows(tmp_path / "data", "test"))
    assert {r["source"] for r in test_rows} == {"synthetic", "abc"}  # test pairs are never weighted
    assert sum(r["source"] == "abc" for r in test_rows) == per["abc"]["pairs"]["test"]
    assert {r["source_kind"] for r in test_rows} == {"synthetic", "real"}
    # A source's split does not depend on the other sources beside it (alone, r99 is no duplicate).
    assert single.sources["abc"]["units"] == {**per["abc"]["units"], "train": per["abc"]["units"]["train"] + 1}
    for name in ("parts_by_cells.png", "parts_by_cells_heldout.png"):
        assert (tmp_path / "data" / name).stat().st_size > 1000


def test_the_command_line_takes_named_sources(two_sources, tmp_path):
    synthetic, real = two_sources
    out = tmp_path / "data"
    done = subprocess.run([sys.executable, "-m", "csgpt", "dataset", f"synthetic={synthetic}", f"kicad={real}",
                           "--weight", "kicad=0.5", "-o", str(out), "--workers", "1", "--no-progress",
                           "--max-orderings", "2"], capture_output=True, text=True)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "kicad (real, weight 0.5): 12 parts, 0 sub-parts" in done.stdout
    sources = json.loads((out / "dataset.json").read_text())["summary"]["sources"]
    assert sources["kicad"]["train_rows"] < sources["kicad"]["pairs"]["train"]
    refused = subprocess.run([sys.executable, "-m", "csgpt", "dataset", f"mine={real}", "-o", str(out)],
                             capture_output=True, text=True)  # fmt: skip
    assert refused.returncode != 0 and "--licence mine=TEXT" in refused.stderr


def test_the_model_card_records_the_mix(two_sources, tmp_path):
    from csgpt.train.model_card import read_model_card, write_model_card

    synthetic, real = two_sources
    data = tmp_path / "data"
    build_dataset(parse_sources([f"synthetic={synthetic}", f"mfcad={real}"], ["mfcad=3"]), data,
                  DatasetOptions(max_orderings=2, workers=1), progress=False)  # fmt: skip
    (tmp_path / "model").mkdir()
    write_model_card(tmp_path / "model", {"prompt": {}, "data": {"path": str(data)}})
    sources = {s["name"]: s for s in read_model_card(tmp_path / "model")["data"]["sources"]}
    assert sources["mfcad"]["licence"] == KNOWN_SOURCES["mfcad"].licence and sources["mfcad"]["weight"] == 3.0
    assert sources["synthetic"]["kind"] == "synthetic"
    assert sources["mfcad"]["train_share"] + sources["synthetic"]["train_share"] == pytest.approx(1.0, abs=1e-3)
    assert sources["mfcad"]["train_share"] > 0.6
