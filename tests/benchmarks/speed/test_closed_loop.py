from __future__ import annotations

import math

import numpy as np

from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.planners import make_policy
from sapomdp.benchmarks.speed.closed_loop import closed_loop_episode, step_reward


def test_an_episode_is_scored_and_reproducible(kinematic: SAConfig) -> None:
    first = closed_loop_episode(kinematic, make_policy)
    assert set(first) == {"return", "success", "steps"}
    assert first["success"] in (0.0, 1.0)
    assert 1 <= first["steps"] <= kinematic.episode.max_steps
    assert math.isfinite(first["return"])
    assert closed_loop_episode(kinematic, make_policy) == first  # same seeds, same episode


def test_step_reward_pays_progress_and_the_goal(kinematic: SAConfig) -> None:
    model = SharedAutonomyPOMDP.from_config(kinematic)
    r = model.rewards
    start = np.asarray(kinematic.scene.ee_start, dtype=np.float64)
    goal = model.environment.goals[0]
    assert step_reward(model, start, start, 0) == -r.step_cost
    toward = start + 0.01 * (goal - start) / np.linalg.norm(goal - start)
    assert math.isclose(
        step_reward(model, start, toward, 0), r.progress_reward * 0.01 - r.step_cost
    )
    # Reaching a goal pays only its progress; the grasp pays the goal reward or the penalty.
    assert math.isclose(
        step_reward(model, start, goal, 0),
        r.progress_reward * float(np.linalg.norm(goal - start)) - r.step_cost,
    )
    assert step_reward(model, goal, goal, 0, grasped=0) == r.goal_reward
    assert step_reward(model, goal, goal, 1, grasped=0) == -r.wrong_goal_penalty
