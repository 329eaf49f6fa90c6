import re

import numpy as np
import pytest

from csgpt.errors import CsgptError
from csgpt.synth.edits import EDIT_KINDS, apply_change, draw_edit, get_value, make_edit
from csgpt.synth.families import FAMILIES
from csgpt.synth.families.base import Draw

GROWS = ("thicker", "wider", "longer", "taller", "increase", "add")
SHRINKS = ("thinner", "narrower", "shorter", "lower", "reduce", "remove")


def edits_of(family, kind, count=40, seed=0):
    """Edits of one kind on ``count`` checked parameter sets of a family (those the kind applies to)."""
    rng, found = np.random.default_rng(seed), []
    for _ in range(count):
        params = FAMILIES[family].sample(rng)
        while FAMILIES[family].problems(params):
            params = FAMILIES[family].sample(rng)
        edit = make_edit(family, params, kind, Draw(rng))
        if edit is not None:
            found.append(edit)
    return found


def leaves(value, path=""):
    """Every leaf of a parameter set as ``path -> value`` (list items as ``[i]``)."""
    if isinstance(value, dict):
        return {k: v for key, item in value.items() for k, v in leaves(item, f"{path}.{key}" if path else key).items()}
    if isinstance(value, list):
        return {k: v for i, item in enumerate(value) for k, v in leaves(item, f"{path}[{i}]").items()}
    return {path: value}


def numbers(text):
    return [float(x) for x in re.findall(r"\d+(?:\.\d+)?", text)]


KINDS = [(family, kind) for family, kinds in EDIT_KINDS.items() for kind in kinds]


def test_edits_cover_families_and_kinds():
    assert len(EDIT_KINDS) >= 5
    assert all(len(kinds) >= 2 for kinds in EDIT_KINDS.values())
    assert all(family in FAMILIES for family in EDIT_KINDS)


def test_triples_depend_on_seed_and_index_alone():
    assert [draw_edit(3, i) for i in range(20)] == [draw_edit(3, i) for i in range(20)]
    assert draw_edit(3, 5) != draw_edit(4, 5) and draw_edit(3, 5) != draw_edit(3, 6)
    drawn = {(e.family, e.kind) for e in (draw_edit(0, i) for i in range(400))}
    assert drawn == {(f, k.name) for f, k in KINDS}  # every kind is drawn


@pytest.mark.parametrize(("family", "kind"), KINDS, ids=[f"{f}-{k.name}" for f, k in KINDS])
def test_each_kind_changes_its_parameter_alone_and_passes_the_checks(family, kind):
    edits = edits_of(family, kind)
    assert len(edits) >= 5, f"{family}/{kind.name} applies to few parts"
    for e in edits:
        assert FAMILIES[family].problems(e.after) == []
        assert FAMILIES[family].recipe(e.after) != FAMILIES[family].recipe(e.before)
        assert apply_change(e.before, e.parameter, e.new) == e.after
        assert get_value(e.before, e.parameter) == e.old
        before, after = leaves(e.before), leaves(e.after)
        changed = {p for p in before.keys() | after.keys() if before.get(p, "absent") != after.get(p, "absent")}
        if e.new is None:  # an item removed: the list is the one before without it
            head, index = re.fullmatch(r"(.+)\[(\d+)\]", e.parameter).groups()
            items = list(get_value(e.before, head))
            del items[int(index)]
            assert get_value(e.after, head) == items and all(p.startswith(head + "[") for p in changed)
        else:
            pattern = re.escape(e.parameter).replace(r"\[\*\]", r"\[\d+\]")
            assert changed and all(re.fullmatch(pattern, p) for p in changed), (e.parameter, changed)


@pytest.mark.parametrize(("family", "kind"), KINDS, ids=[f"{f}-{k.name}" for f, k in KINDS])
def test_instructions_say_the_change(family, kind):
    for e in edits_of(family, kind, count=20, seed=1):
        assert len(e.instructions) >= 3 and len(set(e.instructions)) == len(e.instructions)
        context = {
            float(v) for v in leaves(e.before).values() if isinstance(v, int | float) and not isinstance(v, bool)
        }
        numeric = isinstance(e.new, int | float) and not isinstance(e.new, bool) and not isinstance(e.old, bool)
        allowed = context | ({float(e.old), float(e.new), float(abs(e.new - e.old))} if numeric else set())
        for text in e.instructions:
            assert set(numbers(text)) <= allowed, (text, e.parameter, e.old, e.new)
            words = text.split()
            if numeric and e.new and e.old and any(w in words for w in GROWS):
                assert e.new > e.old, text
            if numeric and e.new and e.old and any(w in words for w in SHRINKS):
                assert e.new < e.old, text
        if numeric and e.new:  # the new value, or the difference, is written out
            said = {n for text in e.instructions for n in numbers(text)}
            assert float(e.new) in said or float(abs(e.new - e.old)) in said, e.instructions


def test_a_known_edit_and_its_phrasings():
    plate = {"length": 100, "width": 60, "thickness": 10, "rows": 2, "cols": 3, "pitch_x": 30, "pitch_y": 30,
             "hole_d": 6, "cbore_d": 11, "cbore_depth": 4, "slot": False, "slot_depth": 3}  # fmt: skip
    thickness = next(k for k in EDIT_KINDS["plate"] if k.name == "thickness")
    rng = np.random.default_rng(0)
    found = {e.new: e for e in (make_edit("plate", plate, thickness, Draw(rng)) for _ in range(50))}
    assert set(found) == {5, 6, 8, 12, 15}  # preferred thicknesses within 5 mm
    e = found[12]
    assert e.parameter == "thickness" and e.old == 10 and e.after == {**plate, "thickness": 12}
    assert e.instructions == (
        "make the plate 2 mm thicker",
        "increase the thickness of the plate by 2 mm",
        "change the thickness of the plate from 10 mm to 12 mm",
        "make the plate 12 mm thick",
    )


def test_parameter_paths():
    p = {"t": 1, "bosses": [{"d": 8, "h": 5}, {"d": 10, "h": 5}]}
    assert apply_change(p, "bosses[*].h", 9) == {"t": 1, "bosses": [{"d": 8, "h": 9}, {"d": 10, "h": 9}]}
    assert apply_change(p, "bosses[1]", None) == {"t": 1, "bosses": [{"d": 8, "h": 5}]}
    assert apply_change(p, "bosses[0].d", 12)["bosses"][0]["d"] == 12 and p["bosses"][0]["d"] == 8
    assert get_value(p, "bosses[*].h") == 5
    with pytest.raises(ValueError, match="no parameter path"):
        apply_change(p, "bosses[x]", 1)


def test_triples_are_written_the_same_and_a_stopped_run_resumes(tmp_path):
    pytest.importorskip("OCP")
    from csgpt.synth.edit_corpus import EDITS_MANIFEST, read_edits_manifest, synthesize_edits

    first = synthesize_edits(2, tmp_path / "a", seed=5, workers=1, progress=False)
    assert (first.written, first.kept, first.failed) == (2, 0, {})
    (tmp_path / "a" / "edit-000001-after.step").unlink()  # a triple with a file gone is made again, whole
    resumed = synthesize_edits(4, tmp_path / "a", seed=5, workers=1, progress=False)
    assert (resumed.written, resumed.kept) == (3, 1)
    whole = synthesize_edits(4, tmp_path / "b", seed=5, workers=1, progress=False)
    assert whole.written == 4
    for name in sorted(p.name for p in (tmp_path / "b").iterdir()):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    records = read_edits_manifest(tmp_path / "a")
    assert [r["index"] for r in records] == [0, 1, 2, 3]
    assert all(r["instructions"] and r["status"] == "written" for r in records)
    with pytest.raises(CsgptError, match="seed 5, not 6"):
        synthesize_edits(1, tmp_path / "a", seed=6, workers=1, progress=False)
    assert (tmp_path / "a" / EDITS_MANIFEST).is_file()
