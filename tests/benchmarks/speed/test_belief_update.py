from __future__ import annotations

import math

import pytest

from sapomdp.benchmarks.speed.belief_update import belief_update_ms


@pytest.mark.parametrize("n_goals", [3, 100, 1000])
def test_an_update_takes_a_positive_time(n_goals: int) -> None:
    ms = belief_update_ms(n_goals, repeats=5)
    assert math.isfinite(ms) and 0 < ms < 1000
