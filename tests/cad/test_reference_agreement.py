"""The fast checks against the CAD kernel's reference checks, on labelled pairs and the examples.

Every pair of :func:`tests.csg.pairs.generate_pairs` (axis-aligned) and of
:func:`tests.csg.tilted_pairs.generate_tilted_pairs` (tilted planes) goes through
:func:`check_part` and :func:`reference_check_part` as a two-cell part; both must give the
verdicts the pair was built with, agree with each other on every cell, and agree on every
volume and contact area.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ProcessPoolExecutor

import pytest

from csgpt.csg import Part, check_part, tolerances
from csgpt.csg.checks import PartCheck
from csgpt.examples import EXAMPLES
from tests.csg.pairs import RELATIONS, LabelledPair, generate_pairs
from tests.csg.tilted_pairs import generate_tilted_pairs

pytest.importorskip("OCP", reason="the reference checks need the CAD kernel: pip install 'csgpt[cad]'")

from csgpt.cad.reference import reference_check_part  # noqa: E402

PAIRS = 500
SEED = 2025
WORKERS = min(2, os.cpu_count() or 1)
Checks = tuple[PartCheck, PartCheck]


def _close(fast: float, reference: float) -> bool:
    """Equal to 1e-6 relative or 1e-6 absolute (volumes in mm^3, areas in mm^2)."""
    if math.isinf(fast) or math.isinf(reference):
        return fast == reference
    return abs(fast - reference) <= max(1e-6, 1e-6 * abs(reference))


def _relative_error(fast: float, reference: float) -> float:
    if math.isinf(fast) or math.isinf(reference):
        return 0.0 if fast == reference else math.inf
    return abs(fast - reference) / max(1.0, abs(reference))


def _reference(pair: LabelledPair) -> PartCheck:
    return reference_check_part([pair.a, pair.b])


FAMILIES = {"aligned": generate_pairs, "tilted": generate_tilted_pairs}


@pytest.fixture(scope="module", params=sorted(FAMILIES))
def checked(request: pytest.FixtureRequest) -> list[tuple[LabelledPair, PartCheck, PartCheck]]:
    pairs = FAMILIES[request.param](PAIRS, SEED)
    with ProcessPoolExecutor(WORKERS) as pool:
        references = list(pool.map(_reference, pairs, chunksize=25))
    return [(p, check_part([p.a, p.b]), r) for p, r in zip(pairs, references)]


def _verdicts(check: PartCheck) -> tuple[bool, bool, tuple[bool, ...], tuple[bool, ...]]:
    """(overlap, touching, each cell empty, each cell bounded) of a two-cell check."""
    overlap = (0, 1) in check.overlaps
    touching = overlap or (0, 1) in check.contacts
    empty = tuple(v <= tolerances.VOLUME for v in check.volumes)
    return overlap, touching, empty, check.bounded


def _report(failures: list[str]) -> str:
    return f"{len(failures)} failures, first ones:\n" + "\n".join(failures[:5])


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_relations_are_equally_many(family: str) -> None:
    pairs = FAMILIES[family](PAIRS, SEED)
    counts = {r: sum(p.relation == r for p in pairs) for r in RELATIONS}
    assert set(counts.values()) == {PAIRS // len(RELATIONS)}, counts


def test_verdicts_match_the_labels(checked: list[tuple[LabelledPair, PartCheck, PartCheck]]) -> None:
    failures = []
    for i, (pair, fast, reference) in enumerate(checked):
        for name, check in (("fast", fast), ("reference", reference)):
            overlap, touching, empty, bounded = _verdicts(check)
            if (overlap, touching) != (pair.overlap, pair.touching) or any(empty) or not all(bounded):
                failures.append(f"#{i} {pair.relation}/{pair.variant}: {name} says {_verdicts(check)}: {pair}")
    assert not failures, _report(failures)


def test_fast_and_reference_agree(checked: list[tuple[LabelledPair, PartCheck, PartCheck]]) -> None:
    failures = []
    worst = 0.0
    for i, (pair, fast, reference) in enumerate(checked):
        if _verdicts(fast) != _verdicts(reference):
            failures.append(f"#{i} verdicts {_verdicts(fast)} != {_verdicts(reference)}: {pair}")
        shared = [(fast.overlaps.get((0, 1), 0.0), reference.overlaps.get((0, 1), 0.0))]
        for f, r in [*zip(fast.volumes, reference.volumes), *shared]:
            worst = max(worst, _relative_error(f, r))
            if not _close(f, r):
                failures.append(f"#{i} volume {f!r} != {r!r}: {pair}")
    print(f"\nworst volume error over {len(checked)} pairs: {worst:.2e} (relative, or absolute below 1 mm^3)")
    assert not failures, _report(failures)


def test_contact_areas_agree(checked: list[tuple[LabelledPair, PartCheck, PartCheck]]) -> None:
    failures = []
    worst = 0.0
    for i, (pair, fast, reference) in enumerate(checked):
        if (0, 1) in fast.overlaps:
            continue
        f, r = fast.contacts.get((0, 1), 0.0), reference.contacts.get((0, 1), 0.0)
        worst = max(worst, _relative_error(f, r))
        if not _close(f, r):
            failures.append(f"#{i} {pair.relation}/{pair.variant}: contact {f!r} != {r!r}: {pair}")
    print(f"\nworst contact area error: {worst:.2e} (relative, or absolute below 1 mm^2)")
    assert not failures, _report(failures)


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_reference_checks_the_examples_alike(name: str) -> None:
    part: Part = EXAMPLES[name]()
    fast, reference = check_part(part), reference_check_part(part)
    assert fast.bounded == reference.bounded
    assert all(_close(f, r) for f, r in zip(fast.volumes, reference.volumes)), (fast.volumes, reference.volumes)
    assert fast.overlaps.keys() == reference.overlaps.keys()
    assert all(_close(fast.overlaps[k], reference.overlaps[k]) for k in fast.overlaps)
    fast_contacts = {k: v for k, v in fast.contacts.items() if k not in fast.overlaps}
    assert fast_contacts.keys() == reference.contacts.keys()
    assert all(_close(fast_contacts[k], reference.contacts[k]) for k in fast_contacts)
    assert fast.components == reference.components
    assert fast.valid == reference.valid
