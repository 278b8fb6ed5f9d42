"""The environment's spaces, from the SAPOMDP (shared with the dataset exports, so a recorded
dataset has the spaces of ``sapomdp/SharedAutonomy-v0``)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from sapomdp.autonomy.model import SharedAutonomyPOMDP


def observation_space(model: SharedAutonomyPOMDP, observe_belief: bool) -> spaces.Dict:
    """``ee_position`` (3,) and ``goal_positions`` (N, 3) in the workspace box (m, float32),
    ``operator_input`` (the model's observations), and with ``observe_belief`` the belief."""
    env = model.environment
    low = env.workspace_low.astype(np.float32)
    high = env.workspace_high.astype(np.float32)
    n = model.n_goals
    parts: dict[str, spaces.Space[Any]] = {
        "ee_position": spaces.Box(low, high, dtype=np.float32),
        "goal_positions": spaces.Box(np.tile(low, (n, 1)), np.tile(high, (n, 1)), dtype=np.float32),
        "operator_input": spaces.Discrete(model.n_observations),
    }
    if observe_belief:
        parts["belief"] = spaces.Box(0.0, 1.0, (n,), dtype=np.float32)
    return spaces.Dict(parts)


def discrete_action_space(model: SharedAutonomyPOMDP) -> spaces.Discrete:
    """The SAPOMDP's actions: stay, the axis motions, grasp."""
    return spaces.Discrete(model.n_actions)


def continuous_action_space() -> spaces.Box:
    """The continuous variant: a direction (x, y, z) in units of the step size and a grasp
    score, each in [-1, 1] (a new space each call: a space carries its own random stream)."""
    return spaces.Box(-1.0, 1.0, (4,), dtype=np.float32)
