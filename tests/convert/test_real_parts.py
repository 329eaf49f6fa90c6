"""The converter on real STEP parts that nobody here made (../shared/data)."""

from pathlib import Path

import numpy as np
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
# Real ABC parts that GEOUNED 1.6.2 gets wrong at its defaults, each with the GEOUNED settings
# and the number of repairs that give verified cells (see test_mended_abc_parts_...).
MENDED_ABC = {
    "00001906": ("all-faces", 0),  # slivers lose their faces under 0.01 mm^2 and overlap
    "00002196": ("default", 1),  # half-round edges lose their corners beside the flat faces
    "00008422": ("default", 0),  # the kernel empties a solid of 173 mm^3: refereed and built again
    "00509745": ("default", 1),  # the STEP's solids overlap: the part is their union
}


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


def _sampled_mismatch(step_path: str, cells: list, points: int = 2000) -> tuple[int, int]:
    """Points of the solid's box where the CAD kernel's point test and the cells disagree, and
    points that more than one cell holds: a check that uses no boolean operation at all."""
    from OCP.BRepClass3d import BRepClass3d_SolidClassifier
    from OCP.gp import gp_Pnt
    from OCP.TopAbs import TopAbs_IN, TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer

    step = read_step(step_path)
    classifiers = []
    explorer = TopExp_Explorer(step.shape, TopAbs_SOLID)
    while explorer.More():
        classifiers.append(BRepClass3d_SolidClassifier(explorer.Current()))
        explorer.Next()
    samples = np.random.default_rng(0).uniform(step.box[0], step.box[1], (points, 3))
    in_cad = []
    for x, y, z in samples:
        states = []
        for classifier in classifiers:
            classifier.Perform(gp_Pnt(float(x), float(y), float(z)), 1e-7)
            states.append(classifier.State() == TopAbs_IN)
        in_cad.append(any(states))
    holders = sum(c.contains(samples).astype(int) for c in cells)
    return int(np.sum(np.array(in_cad) != (holders > 0))), int(np.sum(holders > 1))


def test_mended_abc_parts_convert_and_verify_with_the_settings_and_repairs_they_need(tmp_path):
    needs_freecad()
    files = [shared_data("abc-aligned-large", f"{name}.step") for name in MENDED_ABC]
    convert_all(files, tmp_path, ConvertOptions(max_cells=100), workers=1, progress=False)
    _check_converted(tmp_path, len(files))
    for r in read_manifest(tmp_path):
        settings, repairs = MENDED_ABC[Path(r["source"]).stem]
        assert (r["geouned_settings"], len(r["repairs"])) == (settings, repairs), r
        assert r["csg_volume"] == pytest.approx(r["cad_volume"], rel=1e-4)
        assert _sampled_mismatch(r["source"], read_script_file(r["output"]).cells) == (0, 0)


def test_mfcad_parts_convert_and_verify(tmp_path):
    needs_freecad()
    files = [shared_data("mfcad-aligned", f"{name}.step") for name in MFCAD_SAMPLE]
    convert_all(files, tmp_path, ConvertOptions(max_cells=100), progress=False)
    _check_converted(tmp_path, len(files))


@pytest.mark.slow
def test_all_large_abc_parts_convert_and_verify(tmp_path):
    """All 38, 6 of them with fallback settings or repairs (about 130 s on one core)."""
    needs_freecad()
    convert_all([shared_data("abc-aligned-large")], tmp_path, ConvertOptions(max_cells=100), workers=1, progress=False)
    _check_converted(tmp_path, 38)
    records = read_manifest(tmp_path)
    assert sum(r["geouned_settings"] != "default" or bool(r["repairs"]) for r in records) == 6
