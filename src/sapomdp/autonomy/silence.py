"""Silence as evidence: the reactive operator model the filter and the planners' model share.

With ``belief.silence = "ignore"`` the operator presses at a fixed rate whatever
the robot does, so a step without input says nothing about the goal. A *reactive* operator
(``operator.kind = "reactive"`` or ``"corrective"``, :mod:`sapomdp.autonomy.operators`) lets go
while the robot goes their way and presses when it does not; under
``belief.silence = "reactive"`` the robot models that:

- the operator reacts to the end-effector motion they saw ``delay`` steps ago, from
  ``p[t−d−1]`` to ``p[t−d]`` (``d = round(belief.silence_delay / dt)``; positions before the
  start count as the start, so the first steps show no motion);
- ``P(press | g) = press_when_stalled`` if that motion made less than ``tolerance`` m of progress
  toward ``g``'s goal point (it stalled or strayed), or if the end effector is within reach of
  ``g`` (the operator asks for the grasp there), else ``press_when_progressing``;
- ``P(none | g) = 1 − P(press | g)`` and, for a key or the grasp request,
  ``P(o | g) = P(press | g) · P(o | g, press)`` (the intent likelihood's term). So silence is
  evidence for the goals the robot was heading to, and a press evidence against them;
- under the filter's *inconsistent* operator mode the keys are random but the presses come as
  above: inconsistency is about *which* key, not *when*. (A motion-independent press rate there
  would make every silent stall — the start, direct teleop — evidence for inconsistency and
  flatten the goal belief.)

With ``belief.silence = "adaptive"`` the robot is not told which kind of operator it has: the
filter tracks the kind jointly with the goal (:class:`~sapomdp.autonomy.belief.GoalBelief`,
modes ``CONSISTENT`` — open-loop —, ``INCONSISTENT``, ``REACTIVE``), exactly and
in log space. An *open-loop* presser presses at ``model.input_probability`` whatever the robot
does (``ignore``'s operator, e.g. ``switching``): its factor ``log q`` / ``log(1 − q)`` is the
same for every goal, so it says nothing about the goal but much about the kind; a *reactive*
one presses as above; an *inconsistent* one presses random keys at the open-loop rate. With
the kind prior one-hot on open-loop (``reactive_prior = 0``, ``inconsistency_prior = 0``) the
filter is ``ignore``'s, on reactive (``reactive_prior = 1``, ``inconsistency_prior = 0``)
``reactive``'s. The planners' state carries the kind's timing (``SAState.reactive``).

A person holds a pressed key for a while (``belief.silence_hold``, ``hold_steps``): the same
key again within that time is the same press, not a new decision about *when* to press. Under
adaptive silence such a repeat still counts as evidence about the goal in every mode, but it
leaves the operator's kind where it was (each mode keeps its probability). Without this, every
press that surprises the reactive mode — typically the first keys after the operator changed
their mind, while the robot still heads for the old goal — counted against the reactive kind
once per control step of the hold instead of once per press (docs/adaptive-silence.md).

The positions seen are the planner's state too: :class:`~sapomdp.autonomy.model.SAState` and the
compiled state vector carry the ``d + 1`` positions before the current one (``history``, oldest
first), so POMCP plans with the same observation model (moving toward an object to see whether
the operator objects is information gathering). The probabilities are in (0, 1) (validated), so
every log-likelihood is finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sapomdp.autonomy.geometry import REACH_TOLERANCE, FloatArray, distances
from sapomdp.config import SAConfig, Silence, steps_of


@dataclass(frozen=True)
class ReactiveSilence:
    """The reactive operator model (module docstring). Distances in m.

    Attributes:
        tolerance: progress per step toward a goal below which the operator presses, m.
        delay_steps: age of the motion the operator reacts to, control steps.
        press_when_stalled: ``P(press | g)`` when the motion seen makes too little progress
            toward ``g`` or the end effector is within reach of ``g``.
        press_when_progressing: ``P(press | g)`` otherwise.
        reach_radius: within this distance of a goal point the operator asks for the grasp, m
            (the model's ``goal_threshold`` plus the reach tolerance, as ``reached_index``).
        adaptive: the operator's kind is inferred (``belief.silence = "adaptive"``), not
            assumed reactive.
        open_loop_press: ``adaptive``: the open-loop kind's ``P(press)``, in (0, 1)
            (``model.input_probability``).
        reactive_prior: ``adaptive``: prior probability that a consistent operator is
            reactive.
        hold_steps: ``adaptive``: a press lasts at least this many control steps (≥ 1; 1: every
            step is a new press); its repeats leave the operator's kind unchanged.
    """

    tolerance: float
    delay_steps: int
    press_when_stalled: float
    press_when_progressing: float
    reach_radius: float
    adaptive: bool = False
    open_loop_press: float = 0.5
    reactive_prior: float = 1.0
    hold_steps: int = 1

    @classmethod
    def from_config(cls, config: SAConfig) -> ReactiveSilence | None:
        """The model ``config.belief`` selects (``reactive`` or ``adaptive``), or ``None`` for
        ``silence = "ignore"``."""
        b, m = config.belief, config.model
        if b.silence is Silence.IGNORE:
            return None
        return cls(
            tolerance=b.silence_tolerance * m.step_size,
            delay_steps=steps_of(b.silence_delay, m.dt),
            press_when_stalled=b.press_when_stalled,
            press_when_progressing=b.press_when_progressing,
            reach_radius=m.goal_threshold + REACH_TOLERANCE,
            adaptive=b.silence is Silence.ADAPTIVE,
            open_loop_press=m.input_probability,
            reactive_prior=b.reactive_prior if b.silence is Silence.ADAPTIVE else 1.0,
            hold_steps=max(1, steps_of(b.silence_hold, m.dt)),
        )

    @property
    def at_goal_press_probability(self) -> float:
        """``P(press | g)`` within reach of ``g`` for a model without the operator's kind in its
        state (PBVI's grid, :func:`~sapomdp.autonomy.grid.operator_input_probs`): the reactive
        kind's ``press_when_stalled``; ``adaptive``: the consistent operator's kinds mixed at
        their prior, ``ρ·press_when_stalled + (1 − ρ)·open_loop_press`` (``ρ``
        ``reactive_prior``: the kind is marginalised at its prior, not learnt)."""
        if not self.adaptive:
            return self.press_when_stalled
        rho = self.reactive_prior
        return rho * self.press_when_stalled + (1.0 - rho) * self.open_loop_press

    @property
    def history_length(self) -> int:
        """Positions kept before the current one: ``delay_steps + 1``."""
        return self.delay_steps + 1

    def initial_history(self, ee: FloatArray) -> FloatArray:
        """The history at the start: every earlier position is the start ``ee``, shape (H, 3)."""
        return np.tile(np.asarray(ee, dtype=np.float64), (self.history_length, 1))

    @staticmethod
    def shifted(history: FloatArray, ee: FloatArray) -> FloatArray:
        """The history one step later, after leaving ``ee``: oldest dropped, ``ee`` appended."""
        return np.vstack([history[1:], np.asarray(ee, dtype=np.float64)[None]])

    @staticmethod
    def seen_motion(history: FloatArray, ee: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Start and end (m) of the motion the operator reacts to at ``ee``."""
        return history[0], (history[1] if len(history) > 1 else np.asarray(ee))

    def press_probability(
        self, history: FloatArray, ee: FloatArray, goal_point: FloatArray
    ) -> float:
        """``P(press | g)`` for one goal point (the planner's model; the compiled step repeats
        these operations in this order)."""
        if float(distances(ee, goal_point)) <= self.reach_radius:
            return self.press_when_stalled
        start, end = self.seen_motion(history, ee)
        progress = float(distances(start, goal_point) - distances(end, goal_point))
        return self.press_when_stalled if progress < self.tolerance else self.press_when_progressing

    def press_probabilities(
        self, history: FloatArray, ee: FloatArray, goals: FloatArray
    ) -> FloatArray:
        """``P(press | g)`` for every goal point (N, 3): shape (N,)."""
        start, end = self.seen_motion(history, ee)
        progress = distances(start, goals) - distances(end, goals)
        stalled = (progress < self.tolerance) | (distances(ee, goals) <= self.reach_radius)
        return np.where(stalled, self.press_when_stalled, self.press_when_progressing)

    def log_factors(
        self, history: FloatArray, ee: FloatArray, operator_input: int, goals: FloatArray
    ) -> FloatArray:
        """The silence model's log-factor of this step's input for every goal, finite:
        ``log(1 − P(press | g))`` for no input (``operator_input`` 0), else ``log P(press | g)``
        (the intent likelihood adds the key's own term). Shape (N,), the same for every
        operator mode; ``adaptive``: (3, N), one row per mode of
        :class:`~sapomdp.autonomy.belief.GoalBelief` (open-loop, inconsistent: the open-loop
        rate; reactive: the reactive one)."""
        press = self.press_probabilities(history, ee, goals)
        reactive = np.log1p(-press) if operator_input == 0 else np.log(press)
        if not self.adaptive:
            return reactive
        q = self.open_loop_press
        open_loop = np.full_like(reactive, math.log1p(-q) if operator_input == 0 else math.log(q))
        return np.stack([open_loop, open_loop, reactive])
