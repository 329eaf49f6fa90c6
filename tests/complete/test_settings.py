"""The decoding settings: one config, its flags made from its fields, every problem said at once."""

from __future__ import annotations

from dataclasses import fields

import pytest

from csgpt.cli import build_parser
from csgpt.cli.flags import given_fields
from csgpt.complete.settings import DecodingConfig
from csgpt.errors import CsgptError


def test_the_defaults():
    d = DecodingConfig()
    assert (d.num_candidates, d.temperature, d.max_new_tokens, d.seed, d.redraws) == (8, 0.8, 768, 0, 144)
    assert d.time_limit == 60.0 and d.threads == 1 and d.stepwise
    assert all(f.metadata["help"] for f in fields(DecodingConfig))


@pytest.mark.parametrize("command", ["complete", "evaluate"])
def test_complete_and_evaluate_take_every_setting_as_a_flag(command):
    head = ["complete", "in.py", "-o", "out"] if command == "complete" else ["evaluate", "--data", "d", "-o", "out"]
    args = build_parser().parse_args(
        [*head, "--time-limit", "5", "--whole", "--num-candidates", "3", "--threads", "2", "--seed", "7"]
    )
    config = DecodingConfig(**given_fields(args, DecodingConfig))
    assert config == DecodingConfig(time_limit=5.0, stepwise=False, num_candidates=3, threads=2, seed=7)
    plain = build_parser().parse_args(head)
    assert DecodingConfig(**given_fields(plain, DecodingConfig)) == DecodingConfig()


def test_the_help_of_each_flag_is_the_fields(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["complete", "--help"])
    shown = " ".join(capsys.readouterr().out.split())
    assert "--time-limit TIME_LIMIT seconds the search may take" in shown
    assert "(default: 60.0)" in shown and "--whole" in shown


def test_every_problem_is_said_at_once():
    bad = DecodingConfig(num_candidates=0, temperature=-1.0, time_limit=0.0, threads=-1, seed=-3)
    with pytest.raises(CsgptError) as info:
        bad.check()
    message = str(info.value)
    for flag in ("--num-candidates", "--temperature", "--time-limit", "--threads", "--seed"):
        assert flag in message
    assert bad.problems(named=str)[0] == "num_candidates must be at least 1, not 0"


def test_an_unknown_setting_is_refused_with_the_known_ones():
    with pytest.raises(CsgptError, match="unknown decoding settings: candidates .*num_candidates"):
        DecodingConfig().with_changes(candidates=3)
