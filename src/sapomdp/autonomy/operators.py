"""Simulated operators: seeded stand-ins for the human at the keyboard.

Each operator has a *true goal* at every step (used for cross-entropy and success) and chooses an
input index (0 = none, else a direction of :func:`~sapomdp.autonomy.geometry.directions`).

- ``silent`` never presses; its goal is the default goal, so the robot must get there alone.
- ``rational`` presses with ``press_probability``: ``grasp`` once its goal is the object the
  loop would grasp (its goal point is the nearest within ``model.goal_threshold`` of the end
  effector, see :func:`wants_grasp`), otherwise a key picked noisily-rationally by progress
  toward its goal (Boltzmann with temperature ``rationality``, m).
- ``switching`` is rational toward ``initial_goal`` until ``switch_step``, then toward ``goal``
  (the paper's bowl → lemon scenario); both are a :class:`RationalOperator`.
- ``inconsistent`` presses random motion keys (never ``grasp``); the belief must stay broad.
- ``reactive`` and ``corrective`` react to the robot (:class:`ReactiveOperator`): they let go
  while the motion they saw makes progress toward their goal and press when it stalls or strays
  (Javdani et al. 2015 saw people give less input when the robot did the work). ``reactive``
  picks keys noisily-rationally as ``rational``; ``corrective`` the key that best counters the
  robot's motion. Both follow ``initial_goal`` → ``goal`` at ``switch_step``, as ``switching``.

Operators that remember what they saw are stateful: :func:`make_operator` builds one per run
(:func:`sapomdp.assembly.build`), and :meth:`ReactiveOperator.act` starts afresh at ``t = 0``, so
nothing carries over from one episode to the next even when a run is reused.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from sapomdp.autonomy.geometry import (
    FloatArray,
    directions,
    distances,
    goal_points,
    reached_index,
)
from sapomdp.autonomy.likelihood import key_log_probs
from sapomdp.config import OperatorKind, SAConfig, steps_of


def wants_grasp(ee: FloatArray, goal: int, goals: FloatArray, threshold: float) -> bool:
    """Whether an operator whose goal is ``goal`` asks for the grasp with the end effector at
    ``ee``: only when the loop would grasp that object, i.e. its goal point is the nearest one
    within ``threshold`` m (:func:`~sapomdp.autonomy.geometry.reached_index`). Within reach of
    its goal but nearer another object's point, a person moves closer first rather than have
    the robot pick up the wrong thing. Points and ``ee`` in m, workspace frame."""
    return reached_index(ee, goals, threshold) == goal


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
        if wants_grasp(ee, goal, self.goals, self.goal_threshold):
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


class ReactiveOperator:
    """An operator who watches the robot and presses only when it does not go their way.

    At step ``t`` the operator has seen the end-effector positions ``p[0..t]`` and judges the
    motion ``p[t−d−1] → p[t−d]`` (``d = delay_steps``, the reaction delay; positions before the
    start count as the start, so they press at first, before the robot has moved):

    - when their goal is the object the loop would grasp (:func:`wants_grasp`) they request
      the grasp; within reach of their goal but nearer another object's point they carry on
      as below, moving closer to their own goal first;
    - while a key is held (``hold_steps`` steps at least once pressed) they keep pressing it;
    - if that motion made at least ``tolerance`` m of progress toward their goal they let go;
    - otherwise they press, with ``press_probability`` (a person does not react to every
      step): ``corrective`` presses the key that best counters the motion error, the direction
      ``u`` maximising ``u · (v − m)`` with ``v`` a step of ``step`` m straight at the goal and
      ``m`` the motion seen (a robot drifting sideways gets the opposite key, one heading away
      the key toward the goal; ties go to the key with more progress toward the goal, then the
      lower index); ``reactive`` picks a key noisily-rationally (Boltzmann over progress,
      temperature ``rationality`` m), as :class:`RationalOperator`.

    Distances in m, in the workspace frame. One instance per run; its memory is reset when
    :meth:`act` is called with ``t = 0``, and :meth:`act` must be called once per step, in order.
    """

    def __init__(
        self,
        schedule: RationalOperator,
        *,
        delay_steps: int,
        hold_steps: int,
        tolerance: float,
        corrective: bool,
    ) -> None:
        self.schedule = schedule  #: goals, keys, step, press rate, rationality, goal switch
        self.delay_steps = delay_steps
        self.hold_steps = max(1, hold_steps)
        self.tolerance = tolerance
        self.corrective = corrective
        self._seen: list[FloatArray] = []
        self._held_key = 0
        self._hold_left = 0

    def goal_at(self, t: int) -> int:
        return self.schedule.goal_at(t)

    def act(self, t: int, ee: FloatArray, rng: np.random.Generator) -> int:
        if t == 0:
            self._seen, self._held_key, self._hold_left = [], 0, 0
        if t != len(self._seen):
            raise ValueError(f"act() at step {t} after {len(self._seen)} steps: one call per step")
        self._seen.append(np.array(ee, dtype=np.float64))
        s = self.schedule
        goal = s.goal_at(t)
        point = s.goals[goal]
        if wants_grasp(ee, goal, s.goals, s.goal_threshold):
            self._hold_left = 0
            return s.grasp_input
        if self._hold_left > 0:
            self._hold_left -= 1
            return self._held_key
        start = self._seen[max(0, t - self.delay_steps - 1)]
        end = self._seen[max(0, t - self.delay_steps)]
        if float(distances(start, point) - distances(end, point)) >= self.tolerance:
            return 0
        if rng.random() >= s.press_probability:
            return 0
        key = (
            self._counter_key(ee, point, end - start)
            if self.corrective
            else self._rational_key(ee, goal, rng)
        )
        self._held_key, self._hold_left = key, self.hold_steps - 1
        return key

    def _rational_key(self, ee: FloatArray, goal: int, rng: np.random.Generator) -> int:
        s = self.schedule
        logp = key_log_probs(ee, s.goals[goal : goal + 1], s.directions, s.step, s.rationality)[0]
        return 1 + int(rng.choice(len(logp), p=np.exp(logp)))

    def _counter_key(self, ee: FloatArray, point: FloatArray, motion: FloatArray) -> int:
        s = self.schedule
        keys = s.directions[1:]  # (K, 3) unit directions
        to_goal = point - ee
        wanted = s.step * to_goal / max(float(np.linalg.norm(to_goal)), 1e-12)
        counter = keys @ (wanted - motion)
        toward = keys @ wanted
        best = np.flatnonzero(counter >= counter.max() - 1e-12 * s.step)
        return 1 + int(best[np.argmax(toward[best])])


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
    rational = RationalOperator(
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
    if o.kind in (OperatorKind.REACTIVE, OperatorKind.CORRECTIVE):
        return ReactiveOperator(
            rational,
            delay_steps=steps_of(o.reaction_delay, config.model.dt),
            hold_steps=steps_of(o.hold_time, config.model.dt),
            tolerance=o.progress_tolerance * step,
            corrective=o.kind is OperatorKind.CORRECTIVE,
        )
    return rational
