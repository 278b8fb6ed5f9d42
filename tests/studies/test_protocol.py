"""Protocols load into validated dataclasses; every kind of bad protocol is one UserError."""

from __future__ import annotations

from pathlib import Path

import pytest

from sapomdp.errors import UserError
from sapomdp.studies.protocol import load_protocol
from tests.studies.conftest import SMALL, write_protocol


def test_the_shipped_example_has_teleop_blend_and_pomcp_on_the_paper_scenario() -> None:
    protocol = load_protocol("example")
    assert protocol.condition_names == ("teleop", "blend", "pomcp")
    assert [c.planner for c in protocol.conditions] == ["teleop", "blend", "pomcp"]
    assert [c.label for c in protocol.conditions] == ["A", "B", "C"]
    assert protocol.scenarios == ("paper",)
    assert protocol.baseline == "teleop"
    assert protocol.targets == ("lemon",)
    assert protocol.trials_per_participant == 3 * (3 + 1)
    assert load_protocol("configs/studies/example.toml").protocol_id == protocol.protocol_id


def test_a_condition_config_has_the_protocol_and_condition_overrides(tmp_path: Path) -> None:
    protocol = load_protocol(write_protocol(tmp_path))
    pomcp = protocol.condition("pomcp").configs["paper"]
    assert pomcp.planner.budget_simulations == 40
    assert pomcp.episode.max_steps == 150
    assert pomcp.episode.backend.value == "kinematic"  # the scenario's arm


def test_editing_what_runs_changes_the_protocol_id(tmp_path: Path) -> None:
    a = load_protocol(write_protocol(tmp_path, SMALL, "a.toml"))
    b = load_protocol(write_protocol(tmp_path, SMALL.replace("= 40", "= 41"), "b.toml"))
    c = load_protocol(write_protocol(tmp_path, 'instructions = "hi"\n' + SMALL, "c.toml"))
    assert a.protocol_id != b.protocol_id
    assert a.protocol_id == c.protocol_id  # instructions do not change what runs


BAD = [
    (SMALL.replace('"planner.kind" = "blend"', '"planner.kind" = "mcts"'), "'mcts' is not one of"),
    (SMALL.replace("trials_per_condition = 2\n", ""), "needs 'trials_per_condition'"),
    (SMALL.replace('scenarios = ["paper"]\n', ""), "needs 'scenarios'"),
    (SMALL.split("[[conditions]]")[0], "needs 'conditions'"),
    (SMALL.replace("trials_per_condition = 2", "trials_per_condition = 0"), "must be >= 1"),
    (SMALL.replace("practice_trials = 1", "practice_trials = -1"), "must be >= 0"),
    (SMALL.replace('["paper"]', '["kitchen"]'), "unknown scenario 'kitchen'"),
    (SMALL.replace('["paper"]', "[]"), "scenarios is empty"),
    (SMALL.replace('["paper"]', '["paper", "paper"]'), "twice"),
    (SMALL.replace('name = "blend"', 'name = "teleop"'), "two conditions have the name"),
    (SMALL.replace('name = "blend"', 'name = "Blend Mode"'), "lowercase letters"),
    (SMALL.replace('"episode.max_steps"', '"episode.seed"'), "episode.seed is set by the study"),
    (SMALL.replace('"planner.kind" = "blend"', '"planner.kindd" = "blend"'), "unknown key"),
    (SMALL + 'baseline = "manual"\n', "key 'baseline' must look like section.key"),
    ('baseline = "manual"\n' + SMALL, "baseline = 'manual' is not a condition"),
    ('targets = ["cup"]\n' + SMALL, "'cup' is not an object"),
    ("trial_seconds = 0\n" + SMALL, "trial_seconds = 0 must be in"),
    ("trials = 3\n" + SMALL, "unknown protocol key 'trials'"),
    (SMALL.replace("trials_per_condition = 2", "trials_per_condition = 400"), "at most 1000"),
    ("scenarios = [\n", "not valid TOML"),
]


@pytest.mark.parametrize(("text", "message"), BAD, ids=[m for _, m in BAD])
def test_bad_protocols_are_one_line_user_errors(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(UserError, match=message.replace("[", r"\[")) as info:
        load_protocol(write_protocol(tmp_path, text))
    assert "\n" not in str(info.value)


def test_one_condition_is_not_a_comparison(tmp_path: Path) -> None:
    one = SMALL.split("[[conditions]]")
    with pytest.raises(UserError, match="at least two"):
        load_protocol(write_protocol(tmp_path, "[[conditions]]".join(one[:2])))


def test_no_teleop_condition_means_no_baseline(tmp_path: Path) -> None:
    text = SMALL.replace('"planner.kind" = "teleop"', '"planner.kind" = "hindsight"')
    assert load_protocol(write_protocol(tmp_path, text)).baseline is None
