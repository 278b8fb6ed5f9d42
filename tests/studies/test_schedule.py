"""A participant's trials: order, practice first, paired seeds, targets, configs."""

from __future__ import annotations

from pathlib import Path

from sapomdp.studies.protocol import load_protocol
from sapomdp.studies.schedule import (
    SEED_STRIDE,
    participant_trials,
    trial_config,
)
from tests.studies.conftest import SMALL, write_protocol


def test_trials_follow_the_order_with_practice_first(tmp_path: Path) -> None:
    protocol = load_protocol(write_protocol(tmp_path))
    trials = participant_trials(protocol, ("blend", "pomcp", "teleop"), 1)
    assert [t.number for t in trials] == list(range(1, 10))
    assert [t.condition for t in trials] == ["blend"] * 3 + ["pomcp"] * 3 + ["teleop"] * 3
    assert [t.practice for t in trials[:3]] == [True, False, False]
    assert [t.name for t in trials[:3]] == [
        "01-blend-paper-practice1",
        "02-blend-paper-1",
        "03-blend-paper-2",
    ]


def test_conditions_share_seeds_and_participants_do_not(tmp_path: Path) -> None:
    protocol = load_protocol(write_protocol(tmp_path))
    order = ("teleop", "blend", "pomcp")
    first = participant_trials(protocol, order, 0)
    second = participant_trials(protocol, order, 1)
    for condition in order:
        seeds = [t.seed for t in first if t.condition == condition and not t.practice]
        assert seeds == [5, 6]  # protocol seed 5, measured k = 0, 1
    practice = {t.seed for t in first if t.practice}
    assert practice == {7}
    assert {t.seed for t in second} == {s + SEED_STRIDE for s in {t.seed for t in first}}


def test_targets_cycle_and_reach_the_config(tmp_path: Path) -> None:
    protocol = load_protocol(write_protocol(tmp_path, 'targets = ["spoon", "bowl"]\n' + SMALL))
    trials = participant_trials(protocol, ("teleop", "blend", "pomcp"), 0)
    assert [t.target for t in trials[:3]] == ["spoon", "spoon", "bowl"]
    config = trial_config(protocol, trials[2], {"operator.kind": "rational"})
    assert config.operator.goal == "bowl"
    assert config.operator.kind.value == "rational"
    assert config.episode.seed == trials[2].seed
    assert config.planner.kind.value == "teleop"


def test_without_targets_the_scenario_goal_is_the_target(tmp_path: Path) -> None:
    protocol = load_protocol(write_protocol(tmp_path))
    trials = participant_trials(protocol, ("teleop", "blend", "pomcp"), 0)
    assert {t.target for t in trials} == {"lemon"}  # the paper scenario's operator.goal
