"""Gymnasium environments of sapomdp, registered by ``import sapomdp``
(:mod:`sapomdp.registration`):

- ``sapomdp/SharedAutonomy-v0``: discrete actions (the SAPOMDP's motions and ``grasp``);
- ``sapomdp/SharedAutonomyContinuous-v0``: a Box [-1, 1]⁴ (direction and grasp score).

Both take the keyword options of :class:`~sapomdp.envs.shared_autonomy.SharedAutonomyEnv`
(``config=``, ``scenario=``, ``backend=``, ``observe_belief=``, ``goal_sampling=``,
``render_mode=``) through ``gymnasium.make``. :mod:`sapomdp.envs.agents` runs sapomdp's own
policies on them.
"""

from __future__ import annotations

import gymnasium as gym

from sapomdp.envs.shared_autonomy import SharedAutonomyEnv
from sapomdp.registration import CONTINUOUS_ID, DISCRETE_ID, register_environments

register_environments(gym)

__all__ = ["CONTINUOUS_ID", "DISCRETE_ID", "SharedAutonomyEnv"]
