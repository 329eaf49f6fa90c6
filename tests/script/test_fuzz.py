"""A few hundred fuzzed scripts through the reader and the checks (the long run is bench/fuzz_reader.py)."""

from __future__ import annotations

from collections import Counter

from hypothesis import HealthCheck, given, settings

from tests.script.fuzz import fuzzed_scripts, read_and_check


def test_any_text_is_read_or_refused_with_its_place_and_checked_or_refused() -> None:
    seen: Counter[str] = Counter()

    @settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(fuzzed_scripts())
    def case(text: str) -> None:
        seen[read_and_check(text)] += 1

    case()
    # The edits must not all die in the reader: some leave a script that goes on to the checks.
    assert seen["refused"] > 0 and seen["checked"] > 0, seen
