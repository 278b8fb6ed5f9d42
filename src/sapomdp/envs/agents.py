"""Agents on the Gymnasium environment, and the one loop that evaluates them.

:class:`PolicyAgent` adapts sapomdp's own policies (POMCP, hindsight, blend, teleop: any
:class:`~sapomdp.core.policy.Policy` with ``action_info(belief)``) to the environment: the
policy reads the environment's belief (the loop's :class:`~sapomdp.autonomy.belief.GoalBelief`)
and its action becomes the environment's action. A learned agent is any object with ``reset``
and ``act``; :func:`run_episodes` evaluates either the same way.

The environment arbitrates every agent's action with the SAPOMDP's fixed blend, so ``blend``
and ``teleop`` run here with that arbitration, not their own (confidence blending, direct
teleoperation) as in ``sapomdp demo``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.planners import make_policy
from sapomdp.autonomy.run import RandomStreams
from sapomdp.config import PlannerKind
from sapomdp.core.policy import Policy
from sapomdp.envs.options import ActionKind, parse_option
from sapomdp.envs.shared_autonomy import SharedAutonomyEnv


class Agent(Protocol):
    """Chooses the environment's actions."""

    def reset(self, seed: int) -> None:
        """A new episode; ``seed`` seeds the agent's own random choices."""
        ...

    def act(self, observation: dict[str, Any], info: dict[str, Any]) -> Any:
        """An element of the environment's action space."""
        ...


class RandomAgent:
    """Uniformly random actions from the environment's action space (a train-free baseline)."""

    def __init__(self, env: SharedAutonomyEnv) -> None:
        self.action_space = env.action_space

    def reset(self, seed: int) -> None:
        self.action_space.seed(seed)

    def act(self, observation: dict[str, Any], info: dict[str, Any]) -> Any:
        return self.action_space.sample()


class PolicyAgent:
    """One of sapomdp's policies driving the environment (discrete or continuous variant).

    Args:
        env: the environment (unwrapped), whose belief the policy reads.
        policy_for_seed: the policy for a planner seed (a new one each episode); it reads a
            :class:`GoalBelief` and returns an action index of the env's model.
    """

    def __init__(
        self, env: SharedAutonomyEnv, policy_for_seed: Callable[[int], Policy[GoalBelief]]
    ) -> None:
        self.env = env
        self._policy_for_seed = policy_for_seed
        self.policy = policy_for_seed(RandomStreams.from_seed(env.config.episode.seed).planner_seed)

    @classmethod
    def from_config(
        cls, env: SharedAutonomyEnv, planner: PlannerKind | str | None = None
    ) -> PolicyAgent:
        """The env config's planner (or ``planner``), seeded from its ``episode.seed``."""
        config = env.config
        if planner is not None:
            kind = parse_option("planner", planner, PlannerKind)
            config = config.replace(planner=dataclasses.replace(config.planner, kind=kind))

        def policy_for_seed(seed: int) -> Policy[GoalBelief]:
            return make_policy(config, env.model, seed)[0]

        return cls(env, policy_for_seed)

    def reset(self, seed: int) -> None:
        """A fresh policy whose planner stream comes from ``seed``, so an episode's decisions
        never depend on the episodes before it."""
        self.policy = self._policy_for_seed(RandomStreams.from_seed(seed).planner_seed)

    def act(self, observation: dict[str, Any], info: dict[str, Any]) -> Any:
        index = int(self.policy.action(self.env.goal_belief))
        if self.env.action_kind is ActionKind.DISCRETE:
            return index
        model = self.env.model
        if index == model.grasp:
            return np.array([0.0, 0.0, 0.0, 1.0], dtype=np.float32)
        return np.array([*model.directions[index], -1.0], dtype=np.float32)


@dataclass(frozen=True)
class EpisodeOutcome:
    """One evaluated episode: its return (undiscounted), length in steps, what was grasped,
    the operator's goal at the end, and success (that goal grasped)."""

    episode_return: float
    steps: int
    grasped: str | None
    true_goal: str
    success: bool


def run_episodes(
    env: SharedAutonomyEnv, agent: Agent, episodes: int, seed: int = 0
) -> list[EpisodeOutcome]:
    """Run ``agent`` for ``episodes`` episodes; episode ``i`` resets the env and the agent with
    the ``i``-th seed spawned from ``seed`` (the same seed, the same outcomes)."""
    seeds = [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(seed).spawn(episodes)]
    outcomes = []
    for episode_seed in seeds:
        observation, info = env.reset(seed=episode_seed)
        agent.reset(episode_seed)
        total, steps, done = 0.0, 0, False
        while not done:
            observation, reward, terminated, truncated, info = env.step(
                agent.act(observation, info)
            )
            total += reward
            steps += 1
            done = terminated or truncated
        grasped = info["grasped"]
        outcomes.append(
            EpisodeOutcome(total, steps, grasped, info["true_goal"], grasped == info["true_goal"])
        )
    return outcomes
