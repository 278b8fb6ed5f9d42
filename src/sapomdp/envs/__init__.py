"""Gymnasium environments of sapomdp, registered on import:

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

DISCRETE_ID = "sapomdp/SharedAutonomy-v0"
CONTINUOUS_ID = "sapomdp/SharedAutonomyContinuous-v0"
_ENTRY_POINT = "sapomdp.envs.shared_autonomy:SharedAutonomyEnv"

if DISCRETE_ID not in gym.registry:
    gym.register(DISCRETE_ID, entry_point=_ENTRY_POINT, kwargs={"action": "discrete"})
if CONTINUOUS_ID not in gym.registry:
    gym.register(CONTINUOUS_ID, entry_point=_ENTRY_POINT, kwargs={"action": "continuous"})

__all__ = ["CONTINUOUS_ID", "DISCRETE_ID", "SharedAutonomyEnv"]
