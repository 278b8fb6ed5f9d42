from __future__ import annotations

import pytest

from sapomdp.autonomy.config import ArmKind, SAConfig
from sapomdp.benchmarks.speed.real_time_factor import real_time_factors


@pytest.mark.slow  # the robosuite Sawyer in MuJoCo, two paper episodes per arm
def test_every_arm_runs_faster_than_zero(paper: SAConfig) -> None:
    rtf = real_time_factors(paper)
    assert set(rtf) == {b.value for b in ArmKind}
    for v in rtf.values():
        assert set(v) == {"rtf", "steps", "success", "planning_ms_mean"}
        assert v["rtf"] > 0
        assert 1 <= v["steps"] <= paper.episode.max_steps
        assert v["planning_ms_mean"] > 0
