"""Parts converted on request are kept by the STEP file's content (csgpt.convert.cache)."""

import pytest

import csgpt.convert.isolated as isolated
from csgpt.convert.cache import cache_folder, cached_part, keep_part
from csgpt.convert.convert import ConvertOptions
from csgpt.convert.isolated import SINGLE_FILE, convert_isolated
from csgpt.examples import EXAMPLES
from tests.helpers import needs_freecad


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("CSGPT_CACHE", str(folder))
    return folder


def test_the_folder_follows_the_environment(tmp_path, monkeypatch):
    monkeypatch.delenv("CSGPT_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache_folder() == tmp_path / "csgpt" / "converted"
    monkeypatch.setenv("CSGPT_CACHE", "")
    assert cache_folder() is None


def test_a_part_is_kept_for_its_bytes_and_options_only(cache, tmp_path):
    step, script = tmp_path / "a.step", tmp_path / "a.py"
    step.write_bytes(b"ISO-10303-21;\none\n")
    script.write_text("the verified part\n")
    keep_part(step, SINGLE_FILE, script)
    assert cached_part(step, SINGLE_FILE).read_text() == "the verified part\n"
    assert cached_part(step, ConvertOptions()) is None  # other options
    step.write_bytes(b"ISO-10303-21;\ntwo\n")
    assert cached_part(step, SINGLE_FILE) is None  # other bytes
    assert [p.suffix for p in cache.iterdir()] == [".py"]  # nothing staged is left


def test_an_unwritable_cache_is_no_error(tmp_path, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setenv("CSGPT_CACHE", str(blocker / "cache"))
    step, script = tmp_path / "a.step", tmp_path / "a.py"
    step.write_bytes(b"ISO-10303-21;\n")
    script.write_text("x\n")
    keep_part(step, SINGLE_FILE, script)
    assert cached_part(step, SINGLE_FILE) is None


def test_a_step_file_is_converted_once_then_read_from_the_cache(cache, tmp_path, monkeypatch):
    needs_freecad()
    from csgpt.cad.export import write_step

    step = write_step(EXAMPLES["boss_plate"]().cells, tmp_path / "boss_plate.step")
    first = convert_isolated(step)
    calls = []
    with monkeypatch.context() as patch:
        patch.setattr(isolated, "convert_all", lambda *a, **k: calls.append(a))
        assert convert_isolated(step) == first and calls == []

    cached_part(step, SINGLE_FILE).write_text("damaged\n")
    assert convert_isolated(step) == first  # converted again, and kept again
    assert cached_part(step, SINGLE_FILE).read_text() != "damaged\n"
