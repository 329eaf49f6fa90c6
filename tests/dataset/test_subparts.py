"""Sub-parts of large parts: connected, within the sizes asked, deduplicated, reproducible, split by source part."""

import json

import numpy as np
import pytest

from csgpt.csg import Cell, Halfspace, XPlane, YPlane, ZPlane, check_part
from csgpt.dataset.build import DatasetOptions, build_dataset, in_test_split, iter_rows
from csgpt.dataset.subparts import draw_subparts, induced_edges
from csgpt.examples import EXAMPLES
from csgpt.script import read_script
from tests.helpers import needs_freecad, shared_data, write_parts_dir

pytest.importorskip("pyarrow")


def box(x0, x1, y0=0.0, y1=10.0, z0=0.0, z1=10.0):
    sides = ((XPlane(x0), 1), (XPlane(x1), -1), (YPlane(y0), 1), (YPlane(y1), -1), (ZPlane(z0), 1), (ZPlane(z1), -1))
    return Cell(tuple(Halfspace(s, sense) for s, sense in sides))


def bar(n, width=10.0):
    """``n`` equal boxes in a row along x: every run of k of them is the same shape moved."""
    return tuple(box(i * width, (i + 1) * width) for i in range(n))


def grid(n, m, lift=0):
    """``n`` by ``m`` boxes of different widths and heights side by side in x and y (each contact a face)."""
    xs = np.cumsum([0, *(5 + 3 * k for k in range(n))])
    ys = np.cumsum([0, *(4 + 2 * k for k in range(m))])
    return tuple(box(xs[i], xs[i + 1], ys[j], ys[j + 1], 0, 7 + i + 2 * j + lift * (i == j)) for i in range(n)
                 for j in range(m))  # fmt: skip


def rng_of(seed):
    return lambda k: np.random.default_rng([seed, k])


def test_draws_are_connected_distinct_and_in_range():
    cells = grid(4, 4)
    edges = sorted(check_part(cells).contacts)
    drawn = draw_subparts(len(cells), edges, 40, 2, 6, rng_of(1))
    assert len(drawn) == 40 and len(set(drawn)) == 40
    for subset in drawn:
        assert 2 <= len(subset) <= 6 and list(subset) == sorted(subset)
        assert check_part([cells[i] for i in subset]).connected
        assert induced_edges(subset, edges) == sorted(check_part([cells[i] for i in subset]).contacts)
    assert {len(s) for s in drawn} == {2, 3, 4, 5, 6}


def test_draws_are_reproducible_and_more_keep_the_first():
    cells = grid(4, 3)
    edges = sorted(check_part(cells).contacts)
    eight = draw_subparts(len(cells), edges, 8, 2, 5, rng_of(7))
    assert eight == draw_subparts(len(cells), edges, 8, 2, 5, rng_of(7))
    assert draw_subparts(len(cells), edges, 16, 2, 5, rng_of(7))[:8] == eight
    assert eight != draw_subparts(len(cells), edges, 8, 2, 5, rng_of(8))


def test_a_part_with_few_connected_sets_gives_what_it_has():
    # Two cells that do not touch: no connected set of two exists.
    apart = (box(0, 10), box(20, 30))
    assert draw_subparts(2, [], 5, 2, 2, rng_of(0)) == []
    assert check_part(apart).contacts == {}
    # A bar of four has three runs of two cells.
    assert sorted(draw_subparts(4, [(0, 1), (1, 2), (2, 3)], 10, 2, 2, rng_of(0))) == [(0, 1), (1, 2), (2, 3)]
    with pytest.raises(ValueError, match="min_cells"):
        draw_subparts(4, [], 1, 3, 2, rng_of(0))


@pytest.fixture
def large_parts(tmp_path):
    parts = {f"g{i:02d}": grid(4, 3 + i % 2, lift=i + 1) for i in range(12)}  # twelve shapes
    parts["bar"] = bar(14)
    parts["small"] = EXAMPLES["manifold"]().cells  # 3 cells: used whole
    return write_parts_dir(tmp_path / "parts", parts)


def built(parts_dir, out, **options):
    opts = DatasetOptions(**{"variant": "order", "max_orderings": 3, "subparts": 6, "subpart_max_cells": 5,
                             "workers": 1, "test_percent": 30, **options})  # fmt: skip
    summary = build_dataset(parts_dir, out, opts, progress=False)
    return summary, json.loads((out / "dataset.json").read_text())


def test_subparts_are_parts_like_any_other(large_parts, tmp_path):
    summary, manifest = built(large_parts, tmp_path / "data")
    units = manifest["parts"]
    assert summary.subparts == sum(bool(u["subpart"]) for u in units) > 30
    assert {u["part_id"] for u in units if not u["subpart"]} == {"small"}
    for u in units:
        assert u["step"] == f"{u['part_id']}.step"  # where the part came from
        if u["subpart"]:
            assert 2 <= u["cells"] == len(u["source_cells"]) <= 5 and u["connected"]
    rows = [*iter_rows(tmp_path / "data", "train"), *iter_rows(tmp_path / "data", "test")]
    assert len(rows) == sum(summary.rows.values())
    sources = {(u["part_id"], u["subpart"]): u for u in units}
    for row in rows:
        whole = read_script(row["input"] + row["output"]).cells
        unit = sources[row["part_id"], row["subpart"]]
        assert len(whole) == unit["cells"] and check_part(whole).valid
        assert row["source"] == "parts" and row["source_kind"] == "unknown"


def test_subparts_are_deduplicated_as_parts_are(large_parts, tmp_path):
    summary, manifest = built(large_parts, tmp_path / "data", subpart_min_cells=2, subpart_max_cells=3)
    of_bar = [u for u in manifest["parts"] if u["part_id"] == "bar"]
    # Every run of k boxes of the bar is one shape moved: one sub-part of 2 cells, one of 3, are kept.
    assert sorted(u["cells"] for u in of_bar) == [2, 3]
    copies = [d for d in manifest["duplicates"] if d["part_id"] == "bar"]
    assert len(copies) == 4 and summary.duplicates >= 4
    kept = {(u["part_id"], u["subpart"]) for u in manifest["parts"]}
    assert all((d["duplicate_of"]["part_id"], d["duplicate_of"]["subpart"]) in kept for d in manifest["duplicates"])


def test_split_holds_out_whole_source_parts(large_parts, tmp_path):
    _, manifest = built(large_parts, tmp_path / "data")
    split_of = {}
    for u in manifest["parts"]:
        assert u["split"] == ("test" if in_test_split(u["part_id"], 30) else "train")
        assert split_of.setdefault(u["part_id"], u["split"]) == u["split"]
    assert set(split_of.values()) == {"train", "test"}
    train = {r["part_id"] for r in iter_rows(tmp_path / "data", "train")}
    test = {r["part_id"] for r in iter_rows(tmp_path / "data", "test")}
    assert train and test and not train & test


def test_same_bytes_resume_and_more_subparts_keep_the_first(large_parts, tmp_path):
    built(large_parts, tmp_path / "a")
    built(large_parts, tmp_path / "b")
    names = sorted(p.name for p in (tmp_path / "a").iterdir() if p.is_file())
    assert any(n.endswith(".parquet") for n in names)
    for name in names:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    work = sorted((tmp_path / "a" / ".work").iterdir())
    assert any("-subparts-" in w.name for w in work)
    for w in work[::2]:  # lose half of the per-part work, sub-part draws too, as a killed run would
        w.unlink()
    built(large_parts, tmp_path / "a")
    for name in names:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    _, few = built(large_parts, tmp_path / "few", subparts=3)
    _, more = built(large_parts, tmp_path / "more", subparts=6)
    cells = {(u["part_id"], u["subpart"]): u.get("source_cells") for u in more["parts"]}
    assert all(cells[u["part_id"], u["subpart"]] == u.get("source_cells") for u in few["parts"]
               if (u["part_id"], u["subpart"]) in cells)  # fmt: skip


def test_a_bad_large_part_is_skipped_with_its_reason(tmp_path):
    overlapping = (*grid(3, 4), box(0, 6, 0, 5, 0, 5))
    folder = write_parts_dir(tmp_path / "parts", {"bad": overlapping, "good": grid(3, 4)})
    summary, manifest = built(folder, tmp_path / "data")
    assert summary.skipped == 1 and {u["part_id"] for u in manifest["parts"]} == {"good"}
    (reason,) = [s for s in manifest["skipped"] if s["part_id"] == "bad"]
    assert "overlap" in reason["reason"] and reason["source"] == "parts"


def test_subparts_of_a_real_mfcad_part(tmp_path):
    step = sorted(shared_data("mfcad-aligned").glob("*.step"))[0]
    needs_freecad()
    from csgpt.convert.convert import ConvertOptions
    from csgpt.convert.runner import convert_all

    parts = tmp_path / "parts"
    convert_all([step], parts, ConvertOptions(max_cells=100), workers=1, progress=False)
    summary, manifest = built(parts, tmp_path / "data", subparts=8, subpart_max_cells=10)
    assert summary.subparts >= 4
    source = read_script((parts / f"{manifest['parts'][0]['part_id']}.py").read_text()).cells
    for u in manifest["parts"]:
        chosen = [source[int(c[1:]) - 1] for c in u["source_cells"]]
        assert 2 <= len(chosen) <= 10 and check_part(chosen).valid


def test_a_gallery_of_subparts(large_parts, tmp_path):
    from csgpt.dataset.gallery import write_gallery

    built(large_parts, tmp_path / "data")
    names = write_gallery(tmp_path / "data", tmp_path / "gallery.png", count=5, columns=3, size=32)
    assert len(set(names)) == 5 and all("~s" in n for n in names)
    assert names == write_gallery(tmp_path / "data", tmp_path / "again.png", count=5, columns=3, size=32)
    assert (tmp_path / "gallery.png").read_bytes() == (tmp_path / "again.png").read_bytes()
    assert (tmp_path / "gallery.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
