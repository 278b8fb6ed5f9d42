"""Simulated operators: seeded stand-ins for the human at the keyboard.

Each operator has a *true goal* at every step (used for cross-entropy and success) and chooses an
input index (0 = none, else a direction of :func:`~sapomdp.autonomy.geometry.directions`).

- ``silent`` never presses; its goal is the default goal, so the robot must get there alone.
- ``rational`` presses with ``press_probability``: ``grasp`` once the end effector is within
  ``model.goal_threshold`` of its goal, otherwise a key picked noisily-rationally by progress
  toward its goal (Boltzmann with temperature ``rationality``, m).
- ``switching`` is rational toward ``initial_goal`` until ``switch_step``, then toward ``goal``
  (the paper's bowl → lemon scenario); both are a :class:`RationalOperator`.
- ``inconsistent`` presses random motion keys (never ``grasp``); the belief must stay broad.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from sapomdp.autonomy.config import OperatorKind, SAConfig
from sapomdp.autonomy.geometry import FloatArray, directions, goal_points, reached_index
from sapomdp.autonomy.likelihood import key_log_probs


class SimulatedOperator(Protocol):
    def goal_at(self, t: int) -> int:
        """Index of the goal the operator wants at step ``t``."""
        ...

    def act(self, t: int, ee: FloatArray, rng: np.random.Generator) -> int:
        """The input index pressed at step ``t`` with the end effector at ``ee`` (m)."""
        ...


@dataclass(frozen=True)
class SilentOperator:
    goal: int

    def goal_at(self, t: int) -> int:
        return self.goal

    def act(self, t: int, ee: FloatArray, rng: np.random.Generator) -> int:
        return 0


@dataclass(frozen=True)
class RationalOperator:
    """Noisy-rational toward ``initial_goal`` before ``switch_step``, toward ``goal`` from then
    on (a ``rational`` operator is one that switches at step 0). ``rationality`` and ``step``
    in m."""

    initial_goal: int
    goal: int
    switch_step: int
    goals: FloatArray
    directions: FloatArray
    step: float
    press_probability: float
    rationality: float
    goal_threshold: float

    @property
    def grasp_input(self) -> int:
        return len(self.directions)

    def goal_at(self, t: int) -> int:
        return self.initial_goal if t < self.switch_step else self.goal

    def act(self, t: int, ee: FloatArray, rng: np.random.Generator) -> int:
        if rng.random() >= self.press_probability:
            return 0
        goal = self.goal_at(t)
        if reached_index(ee, self.goals[goal : goal + 1], self.goal_threshold) is not None:
            return self.grasp_input
        logp = key_log_probs(
            ee, self.goals[goal : goal + 1], self.directions, self.step, self.rationality
        )[0]
        return 1 + int(rng.choice(len(logp), p=np.exp(logp)))


@dataclass(frozen=True)
class InconsistentOperator:
    """Random keys; ``goal`` is its nominal goal, for the metrics."""

    goal: int
    n_inputs: int
    press_probability: float

    def goal_at(self, t: int) -> int:
        return self.goal

    def act(self, t: int, ee: FloatArray, rng: np.random.Generator) -> int:
        if rng.random() >= self.press_probability:
            return 0
        return 1 + int(rng.integers(self.n_inputs - 1))


def make_operator(config: SAConfig) -> SimulatedOperator:
    """The simulated operator the config describes."""
    o = config.operator
    names = list(config.object_names)
    goals = goal_points(config)
    dirs = directions(config.scene.space)
    step = config.model.step_size
    if o.kind is OperatorKind.SILENT:
        return SilentOperator(names.index(config.scene.default_goal))
    if o.kind is OperatorKind.INCONSISTENT:
        goal = names.index(o.goal) if o.goal in names else 0
        return InconsistentOperator(goal, len(dirs), o.press_probability)
    if o.kind is OperatorKind.RATIONAL:
        initial, switch_step = names.index(o.goal), 0
    else:
        initial, switch_step = names.index(o.initial_goal), o.switch_step
    return RationalOperator(
        initial,
        names.index(o.goal),
        switch_step,
        goals,
        dirs,
        step,
        o.press_probability,
        o.rationality,
        config.model.goal_threshold,
    )
