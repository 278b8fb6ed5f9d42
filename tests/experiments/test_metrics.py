"""Sweep metrics read from an episode's records (kinematic arm, a real run)."""

from __future__ import annotations

import itertools
import math

import pytest

from sapomdp.assembly import run_config
from sapomdp.config import load
from sapomdp.experiments.metrics import corrections, episode_metrics, path_length_m

OPPOSITE = ({"+x", "-x"}, {"+y", "-y"}, {"+z", "-z"})


def test_path_length_corrections_and_input_fraction() -> None:
    config = load(None, ['episode.backend="kinematic"', 'operator.kind="inconsistent"'])
    result = run_config(config)
    records = result.records
    hops = [math.dist(a.ee_position, b.ee_position) for a, b in itertools.pairwise(records)]
    assert path_length_m(records) == pytest.approx(sum(hops))
    against = [r for r in records if {r.operator_input, r.robot_action} in OPPOSITE]
    assert against, "random keys against the robot's motion: the test needs some"
    assert corrections(records) == len(against)
    row = episode_metrics(result, config.model.dt)
    assert row["corrections"] == len(against)
    assert row["input_fraction"] == pytest.approx(result.summary.user_inputs / len(records))
    assert 0.0 < row["input_fraction"] <= 1.0
