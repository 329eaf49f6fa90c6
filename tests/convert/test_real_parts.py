"""The converter on real STEP parts that nobody here made (../shared/data)."""

from pathlib import Path

import pytest

from csgpt.convert.convert import ConvertOptions
from csgpt.convert.runner import convert_all, read_manifest
from csgpt.convert.step_file import read_step, unsupported_faces
from csgpt.csg import check_part
from csgpt.script import read_script_file
from tests.helpers import needs_freecad, shared_data

# Real ABC parts whose GEOUNED cells come out axis-aligned: quick enough for every run.
ALIGNED_ABC = ("00000068", "00001728", "00006122")
MFCAD_SAMPLE = ("10-10-19", "10-12-19", "12-12-12-19")


def test_unsupported_abc_parts_are_rejected_with_their_surface_kinds(tmp_path):
    folder = shared_data("abc-unsupported")
    summary = convert_all([folder], tmp_path, progress=False)
    assert summary.converted == 0 and summary.rejected == {"unsupported_surface": 10}
    for record in read_manifest(tmp_path):
        kinds = record["detail"].split(", ")
        assert kinds == unsupported_faces(read_step(record["source"]))
        assert set(kinds) <= {"tilted plane", "tilted cylinder", "cone", "torus", "sphere", "bsplinesurface"}


def test_large_abc_parts_are_rejected_for_their_cell_count_at_the_default(tmp_path):
    needs_freecad()
    folder = shared_data("abc-aligned-large")
    summary = convert_all([folder], tmp_path, progress=False)
    assert summary.rejected == {"too_many_cells": 38}
    assert all(11 <= r["cells"] <= 100 for r in read_manifest(tmp_path))


def _check_converted(tmp_path: Path, count: int) -> None:
    records = read_manifest(tmp_path)
    failed = [(Path(r["source"]).name, r["reason"], r["detail"]) for r in records if r["status"] != "converted"]
    assert len(records) == count and not failed, failed
    for r in records:
        assert r["csg_volume"] == pytest.approx(r["cad_volume"], rel=1e-3)


def test_aligned_abc_parts_convert_and_verify_with_more_cells_allowed(tmp_path):
    needs_freecad()
    files = [shared_data("abc-aligned-large", f"{name}.step") for name in ALIGNED_ABC]
    convert_all(files, tmp_path, ConvertOptions(max_cells=100), progress=False)
    _check_converted(tmp_path, len(files))
    for r in read_manifest(tmp_path):
        result = check_part(read_script_file(r["output"]).cells)
        assert result.valid and sum(result.volumes) == pytest.approx(r["cad_volume"], rel=1e-3)


def test_mfcad_parts_convert_and_verify(tmp_path):
    needs_freecad()
    files = [shared_data("mfcad-aligned", f"{name}.step") for name in MFCAD_SAMPLE]
    convert_all(files, tmp_path, ConvertOptions(max_cells=100), progress=False)
    _check_converted(tmp_path, len(files))


@pytest.mark.slow
def test_large_abc_parts_convert_or_fail_verification(tmp_path):
    """31 of the 38 convert and verify; GEOUNED's cells for the other 7 overlap or miss volume."""
    needs_freecad()
    convert_all([shared_data("abc-aligned-large")], tmp_path, ConvertOptions(max_cells=100), progress=False)
    records = read_manifest(tmp_path)
    converted = [r for r in records if r["status"] == "converted"]
    assert len(records) == 38 and len(converted) >= 31
    assert {r["reason"] for r in records if r["status"] != "converted"} <= {"overlap", "volume_mismatch"}
    for r in converted:
        assert r["csg_volume"] == pytest.approx(r["cad_volume"], rel=1e-3)
