from __future__ import annotations

import math

from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.planners import make_policy
from sapomdp.benchmarks.speed.model_episode import model_episode


def test_a_model_episode_is_reproducible_per_seed(kinematic: SAConfig) -> None:
    first = model_episode(kinematic, make_policy, seed=3, horizon=6)
    assert set(first) == {"model_return"}
    assert math.isfinite(first["model_return"])
    assert model_episode(kinematic, make_policy, seed=3, horizon=6) == first


def test_seeds_draw_different_episodes(kinematic: SAConfig) -> None:
    returns = {
        model_episode(kinematic, make_policy, seed, horizon=6)["model_return"] for seed in range(4)
    }
    assert len(returns) > 1


def test_no_steps_no_return(kinematic: SAConfig) -> None:
    assert model_episode(kinematic, make_policy, seed=0, horizon=0) == {"model_return": 0.0}
