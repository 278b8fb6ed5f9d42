from __future__ import annotations

import math

import numpy as np
import pytest

from sapomdp.assembly import build
from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.planners import make_policy
from sapomdp.benchmarks.speed.model_episode import build_model_run, model_episode
from sapomdp.benchmarks.speed.paper import with_overrides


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


@pytest.mark.parametrize(
    "overrides",
    [
        [],
        ['belief.silence="reactive"', 'operator.kind="reactive"'],
        ['belief.silence="adaptive"', 'operator.kind="corrective"'],
        ['belief.likelihood="seed"', 'operator.kind="inconsistent"'],
        ['belief.likelihood="seed"', 'belief.silence="reactive"', 'operator.kind="reactive"'],
    ],
    ids=["ignore", "reactive", "adaptive", "seed", "seed-reactive"],
)
def test_the_bench_filters_as_the_loop_does(paper: SAConfig, overrides: list[str]) -> None:
    """The in-model episodes' belief filter is the loop's: on the inputs and motions of a
    closed-loop episode (the simulated operator, the kinematic arm) it gives the loop's
    beliefs step by step, exactly, under every silence model and both likelihoods."""
    config = with_overrides(
        paper, ["episode.backend=kinematic", 'planner.kind="hindsight"', *overrides]
    )
    run = build(config)
    loop = run.loop()
    operator, rng = run.operator, run.streams.operator_rng()
    steps: list[tuple[np.ndarray, int, np.ndarray]] = []
    for t in range(40):
        operator_input = operator.act(t, loop.ee_position, rng)
        loop.step(operator_input, true_goal=operator.goal_at(t))
        steps.append((loop.ee_position, operator_input, loop.belief.log_joint))
        if loop.finished:
            break
    assert len({i for _, i, _ in steps}) > 1  # presses and silences both filtered
    _, _, bench_filter = build_model_run(config, make_policy, seed=0)
    belief = bench_filter.initial(np.asarray(config.scene.ee_start, dtype=np.float64))
    np.testing.assert_array_equal(belief.log_joint, loop.belief_filter.initial(belief.ee).log_joint)
    for ee, operator_input, expected in steps:
        belief = bench_filter.update(belief, ee, operator_input)
        np.testing.assert_array_equal(belief.log_joint, expected)
