import argparse
import json
import math
from pathlib import Path

import numpy as np
import pytest

from csgpt.convert.step_file import read_step, unsupported_faces
from csgpt.errors import CsgptError
from csgpt.synth.families import FAMILIES, ImpossiblePart, Params, check
from csgpt.synth.generate import MANIFEST, build_solid, draw_part, read_manifest, synthesize, write_step
from tests.helpers import needs_freecad


@pytest.fixture
def kernel():
    """Skips where the CAD kernel (the ``cad`` extra) is missing; families and draws need numpy only."""
    pytest.importorskip("OCP")


def drawn(family: str, count: int, seed: int = 0) -> list[Params]:
    """``count`` parameter sets of a family that pass its checks."""
    rng, found = np.random.default_rng(seed), []
    while len(found) < count:
        params = FAMILIES[family].sample(rng)
        if not FAMILIES[family].problems(params):
            found.append(params)
    return found


def numbers(value):
    if isinstance(value, dict):
        for v in value.values():
            yield from numbers(v)
    elif isinstance(value, list):
        for v in value:
            yield from numbers(v)
    elif isinstance(value, int | float) and not isinstance(value, bool):
        yield value


def test_parameters_are_round_millimetres_and_json():
    for family in FAMILIES:
        for params in drawn(family, 25):
            assert json.loads(json.dumps(params)) == params
            assert all(float(x).is_integer() for x in numbers(params)), (family, params)


def test_draws_depend_on_seed_and_index_alone():
    assert draw_part(7, 42) == draw_part(7, 42)
    assert draw_part(7, 42) != draw_part(7, 43) and draw_part(7, 42) != draw_part(8, 42)


@pytest.mark.parametrize(
    ("family", "changes", "expected"),
    [
        ("plate", {"hole_d": 30, "cbore_d": 36, "length": 40, "width": 30}, "does not fit"),
        ("plate", {"cbore_depth": 20, "thickness": 20}, "leave a floor"),
        ("toy_brick", {"stud_d": 10, "pitch": 10}, "studs do not fit"),
        ("u_channel", {"width": 20, "wall": 10}, "no channel"),
        ("shaft", {"diameters": [10, 20], "lengths": [10, 10], "bore_d": 9}, "bore"),
        ("flange", {"pcd": 30, "hub_d": 30}, "cut into the hub"),
        ("slotted_block", {"slots": 2, "width": 20, "slot_w": 10}, "walls under the minimum"),
        ("pillow_block", {"bore_d": 60}, "the bore"),
    ],
)
def test_impossible_parameters_are_refused(family, changes, expected):
    params = {**drawn(family, 1)[0], **changes}
    with pytest.raises(ImpossiblePart) as refused:
        check(family, params)
    assert refused.value.family == family and refused.value.params == params
    assert any(expected in p for p in refused.value.problems), refused.value.problems


def test_every_problem_is_reported_and_bad_input_is_an_error():
    params = {**drawn("toy_brick", 1)[0], "stud_d": 20, "pitch": 8, "height": 0}
    with pytest.raises(ImpossiblePart) as refused:
        check("toy_brick", params)
    assert len(refused.value.problems) >= 2
    with pytest.raises(ImpossiblePart, match="no such family"):
        check("gear", {})
    with pytest.raises(ImpossiblePart, match="malformed"):
        check("plate", {"length": 10})


def expected_volume(family: str, p: Params) -> float | None:
    """The volume of a part from its parameters, for the families where that is short to write."""
    disc = lambda d, h: math.pi * d * d / 4 * h  # noqa: E731
    if family == "shaft":
        return sum(disc(d, h) for d, h in zip(p["diameters"], p["lengths"])) - disc(p["bore_d"], sum(p["lengths"]))
    if family == "plate" and not p["slot"]:
        holes = p["rows"] * p["cols"]
        t, depth = p["thickness"], p["cbore_depth"]
        return p["length"] * p["width"] * t - holes * (disc(p["hole_d"], t - depth) + disc(p["cbore_d"], depth))
    if family == "toy_brick":
        lx, ly, w = p["nx"] * p["pitch"], p["ny"] * p["pitch"], p["wall"]
        hollow = (lx - 2 * w) * (ly - 2 * w) * (p["height"] - w) if p["hollow"] else 0
        return lx * ly * p["height"] + p["nx"] * p["ny"] * disc(p["stud_d"], p["stud_h"]) - hollow
    if family == "boss_plate":
        t = p["thickness"]
        bosses = sum(disc(b["d"], b["h"]) - disc(b["bore_d"], b["h"] + t) for b in p["bosses"])
        return p["length"] * p["width"] * t + bosses
    if family == "stepped_block":
        treads = list(zip(p["lengths"], p["heights"]))
        if p["symmetric"]:
            treads += treads[-2::-1]
        return sum(length * p["width"] * h - disc(p["hole_d"], h) for length, h in treads)
    if family == "flange":
        spigot = disc(p["spigot_d"], p["spigot_h"]) if p["spigot_d"] else 0
        height = p["thickness"] + p["hub_h"] + (p["spigot_h"] if p["spigot_d"] else 0)
        solid = disc(p["diameter"], p["thickness"]) + disc(p["hub_d"], p["hub_h"]) + spigot
        return solid - disc(p["bore_d"], height) - p["bolts"] * disc(p["bolt_d"], p["thickness"])
    return None


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_every_family_makes_readable_solids(family, tmp_path, kernel):
    for k, params in enumerate(drawn(family, 3, seed=11)):
        path = tmp_path / f"{family}-{k}.step"
        write_step(build_solid(check(family, params)), path, path.stem)
        step = read_step(path)
        assert step.solids == 1 and not unsupported_faces(step), (family, params, step.faces)
        expected = expected_volume(family, params)
        if expected is not None:
            assert step.volume == pytest.approx(expected, rel=1e-6), (family, params)


def test_parts_that_cannot_be_made_are_recorded_not_written(tmp_path, monkeypatch, kernel):
    from csgpt.synth import generate
    from csgpt.synth.families import add, box

    apart = build_solid((add(box(0, 0, 0, 10, 10, 10), box(20, 0, 0, 30, 10, 10)),))
    assert generate.solid_problems(apart) == ["the part falls into 2 solids"]

    def impossible(seed, index):
        raise ImpossiblePart("plate", {}, ["no draw in 100 passed the checks"])

    monkeypatch.setattr(generate, "draw_part", impossible)
    summary = synthesize(2, tmp_path, seed=0, workers=1, progress=False)
    assert summary.written == 0 and sum(summary.failed.values()) == 2
    assert not list(tmp_path.glob("*.step"))
    assert all(r["status"] == "failed" and "no draw" in r["reason"] for r in read_manifest(tmp_path))


def test_same_seed_same_bytes_and_resume(tmp_path, kernel):
    one = synthesize(8, tmp_path / "one", seed=5, workers=1, progress=False)
    synthesize(8, tmp_path / "two", seed=5, workers=2, progress=False)
    assert one.written == 8 and not one.failed
    files = sorted(p.name for p in (tmp_path / "one").iterdir())
    assert files == sorted(p.name for p in (tmp_path / "two").iterdir())
    for name in files:
        assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "two" / name).read_bytes(), name
    header = (tmp_path / "one" / "synth-000000.step").read_text()[:400]
    assert "2000-01-01T00:00:00" in header and "'synth-000000'" in header
    records = read_manifest(tmp_path / "one")
    assert [r["index"] for r in records] == list(range(8)) and all(r["family"] in FAMILIES for r in records)

    # Kill mid-run: a torn manifest line and a lost file are made again, to the same bytes.
    manifest = tmp_path / "one" / MANIFEST
    text = manifest.read_text()
    manifest.write_text(text[: text.index("\n", len(text) // 2) + 20])
    (tmp_path / "one" / "synth-000001.step").unlink()
    again = synthesize(10, tmp_path / "one", seed=5, workers=1, progress=False)
    assert again.kept + again.written == 10 and again.written >= 5
    synthesize(10, tmp_path / "two", seed=5, workers=1, progress=False)
    assert sorted(p.name for p in (tmp_path / "one").iterdir()) == sorted(p.name for p in (tmp_path / "two").iterdir())
    for path in (tmp_path / "one").iterdir():
        assert path.read_bytes() == (tmp_path / "two" / path.name).read_bytes(), path.name
    with pytest.raises(CsgptError, match="seed 5"):
        synthesize(2, tmp_path / "one", seed=6, progress=False)


def test_command_line(tmp_path, capsys, kernel):
    from csgpt.cli import synth

    parser = argparse.ArgumentParser()
    synth.add_parser(parser.add_subparsers())
    args = parser.parse_args(
        ["synth", "-n", "3", "-o", str(tmp_path), "--seed", "2", "--workers", "1", "--no-progress"]
    )
    assert args.run(args) == 0
    assert "wrote 3 parts" in capsys.readouterr().out
    assert len(list(tmp_path.glob("synth-*.step"))) == 3
    with pytest.raises(SystemExit):
        args.run(parser.parse_args(["synth", "-n", "-1", "-o", str(tmp_path)]))


def test_written_parts_convert_and_verify(tmp_path, kernel):
    needs_freecad()
    from csgpt.convert.runner import convert_all
    from csgpt.convert.runner import read_manifest as read_converted

    synthesize(24, tmp_path / "steps", seed=1, workers=2, progress=False)
    summary = convert_all([tmp_path / "steps"], tmp_path / "parts", workers=2, progress=False)
    records = read_converted(tmp_path / "parts")
    assert len(records) == 24
    for r in records:
        assert r["status"] == "converted" or r["reason"] in ("too_few_cells", "too_many_cells"), r
        if r["status"] == "converted":
            assert r["csg_volume"] == pytest.approx(r["cad_volume"], rel=1e-3)
    assert summary.converted >= 20
    families = {r["file"]: r["family"] for r in read_manifest(tmp_path / "steps")}
    assert len({families[Path(r["source"]).name] for r in records}) >= 8
