"""Building a real source's folder: source.json, resume, and refusal of a folder built otherwise."""

import json

import pytest

from csgpt.convert.sources import REAL_SOURCES, SOURCE_FILE, RealSource, build_source
from csgpt.errors import CsgptError
from tests.convert.test_step_text import steps  # noqa: F401  (the fixture)


@pytest.fixture()
def source(steps, tmp_path):  # noqa: F811
    """A source of two files that the default filter rejects from their text (no GEOUNED needed)."""
    folder = tmp_path / "models"
    folder.mkdir()
    for name in ("cone", "chamfered"):
        (folder / f"{name}.step").write_bytes(steps[name].read_bytes())
    return RealSource("made-here", str(folder), "MIT", "nothing to install")


def test_a_source_is_built_described_and_resumed(source, tmp_path):
    out = tmp_path / "parts"
    summary = build_source(source, out, progress=False, workers=1)
    assert (summary.converted, summary.rejected, summary.skipped) == (0, {"unsupported_surface": 2}, 0)
    described = json.loads((out / SOURCE_FILE).read_text())
    assert described["source"] == "made-here" and described["licence"] == "MIT" and described["files"] == 2
    assert described["options"]["max_cells"] == 100 and described["options"]["surfaces"] == "aligned"
    again = build_source(source, out, progress=False, workers=1)
    assert (again.converted, again.rejected, again.skipped) == (0, {}, 2)


def test_a_folder_built_with_other_options_is_refused(source, tmp_path):
    out = tmp_path / "parts"
    build_source(source, out, progress=False, workers=1)
    with pytest.raises(CsgptError, match=r"source.json: a build of other options .*give another output folder"):
        build_source(source, out, surfaces="planes", progress=False, workers=1)
    with pytest.raises(CsgptError, match="a build of other sample"):
        build_source(source, out, files=[], sample="none of them", progress=False, workers=1)


def test_an_absent_source_says_what_installs_it(tmp_path):
    kicad = REAL_SOURCES["kicad"]
    with pytest.raises(CsgptError, match=r"no-such-folder: the STEP files of kicad are absent \(make kicad\)"):
        build_source(kicad, tmp_path / "parts", folder=tmp_path / "no-such-folder", progress=False)
