"""Per-episode sweep metrics: one results row and one set of per-step curves per episode.

Definitions (times in s of simulated time, ``t · model.dt``; empty when they do not apply):

- ``success``: the operator's goal (its goal at the last step) was grasped (and, on the Sawyer,
  lifted at least 5 cm).
- ``grasped``: the object grasped (empty: none before ``episode.max_steps``); ``reached``: the
  object within reach at the last step.
- ``time_to_goal_s``: the episode's duration if it succeeded, else empty.
- ``steps``; ``operator_inputs``: steps on which the operator pressed a key (or requested the
  grasp); ``input_fraction``: their share of the steps before the grasp motion.
- ``path_length_m``: distance the end effector travelled, m (the grasp motion included).
- ``corrections``: presses of a motion key pointing against the robot's own action of that step
  (negative dot product): the operator countering the assistance.
- ``mean_entropy_bits``: mean over steps of the goal belief's entropy.
- ``mean_cross_entropy_bits``, ``final_cross_entropy_bits``: cross-entropy of the belief against
  the operator's goal at each step (``-log₂ b(goal)``), mean over steps and at the last step.
- ``time_to_confident_s``: first step at which the belief puts ≥ :data:`CONFIDENT` on the
  episode's true goal (the operator's goal at the last step, the one ``success`` is judged
  against), else empty. For the switching operator this can only happen after the switch if the
  belief sharpens on the final goal.
- ``wrong_grasp``: an object other than the true goal was grasped.
- ``grasp_requests_ignored``: grasp requests with no object within reach.
- ``wrong_belief_steps``: steps on which the belief puts ≥ :data:`CONFIDENT` on an object other
  than the operator's goal *at that step*. After a goal switch the belief is often still
  confident in the old goal for a few steps: these count, and measure how long recovery takes.
- ``wrong_goal_commitment``: ``wrong_grasp`` or ``wrong_belief_steps > 0``.
- ``planning_ms_mean``/``planning_ms_max``: wall-clock planning time per decision. These and
  ``wall_time_s`` are the only fields that depend on the machine; everything else is a function
  of the configuration and seed.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from sapomdp.autonomy.episode import EpisodeResult
from sapomdp.autonomy.geometry import action_names, directions
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.config import Space

#: Belief probability treated as "the robot is sure" (time-to-confident, wrong commitments).
CONFIDENT = 0.9

#: The metric columns of a results row, in order.
METRIC_COLUMNS: tuple[str, ...] = (
    "success",
    "grasped",
    "reached",
    "true_goal",
    "steps",
    "time_to_goal_s",
    "operator_inputs",
    "input_fraction",
    "path_length_m",
    "corrections",
    "mean_entropy_bits",
    "mean_cross_entropy_bits",
    "final_cross_entropy_bits",
    "time_to_confident_s",
    "wrong_grasp",
    "grasp_requests_ignored",
    "wrong_belief_steps",
    "wrong_goal_commitment",
    "planning_ms_mean",
    "planning_ms_max",
    "wall_time_s",
)

#: Columns that depend on the machine's speed, not on configuration and seed.
TIMING_COLUMNS: tuple[str, ...] = ("planning_ms_mean", "planning_ms_max", "wall_time_s")


def _round(x: float | None, digits: int = 9) -> float | None:
    return None if x is None else round(float(x), digits)


def episode_metrics(result: EpisodeResult, dt: float) -> dict[str, Any]:
    """The metric columns for one finished episode (``dt``: the model's step, s)."""
    records: Sequence[StepRecord] = result.records
    s = result.summary
    true_goal = s.true_goal
    reached = s.reached
    confident_t = next((r.t for r in records if r.belief.get(true_goal, 0.0) >= CONFIDENT), None)
    wrong_steps = 0
    for r in records:
        top = max(r.belief, key=r.belief.__getitem__)
        if r.belief[top] >= CONFIDENT and r.operator_goal is not None and top != r.operator_goal:
            wrong_steps += 1
    success = s.success
    decisions = [r for r in records if r.grasp_phase is None]
    return {
        "success": success,
        "grasped": s.grasped if s.grasped is not None else "",
        "reached": reached if reached is not None else "",
        "true_goal": true_goal,
        "steps": int(s.steps),
        "time_to_goal_s": _round(s.time_s) if success else None,
        "operator_inputs": int(s.user_inputs),
        "input_fraction": _round(s.user_inputs / len(decisions)) if decisions else None,
        "path_length_m": _round(path_length_m(records)),
        "corrections": corrections(decisions),
        "mean_entropy_bits": _round(s.mean_entropy_bits),
        "mean_cross_entropy_bits": _round(s.mean_cross_entropy_bits),
        "final_cross_entropy_bits": _round(s.final_cross_entropy_bits),
        "time_to_confident_s": None if confident_t is None else _round(confident_t * dt),
        "wrong_grasp": s.wrong_grasp,
        "grasp_requests_ignored": s.grasp_requests_ignored,
        "wrong_belief_steps": wrong_steps,
        "wrong_goal_commitment": s.wrong_grasp or wrong_steps > 0,
        "planning_ms_mean": _round(s.planning_ms_mean, 4),
        "planning_ms_max": _round(s.planning_ms_max, 4),
        "wall_time_s": _round(s.wall_time_s, 3),
    }


def path_length_m(records: Sequence[StepRecord]) -> float:
    """Distance between consecutive recorded end-effector positions, summed, m."""
    points = np.array([r.ee_position for r in records], dtype=np.float64).reshape(-1, 3)
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))


#: Unit direction of each motion's name (``stay``/``none`` and the grasp move nothing).
_MOTIONS = dict(zip(action_names(Space.THREE_D)[1:], directions(Space.THREE_D)[1:], strict=True))


def corrections(records: Sequence[StepRecord]) -> int:
    """Steps whose motion key points against the robot's action of that step."""
    count = 0
    for r in records:
        u, a = _MOTIONS.get(r.operator_input), _MOTIONS.get(r.robot_action)
        if u is not None and a is not None and float(u @ a) < 0:
            count += 1
    return count


def episode_curves(result: EpisodeResult) -> dict[str, list[float | None]]:
    """Per-step curves for the sidecar file: entropy, cross-entropy (bits) and the belief's
    probability of the operator's goal at each step."""
    records = result.records
    return {
        "entropy_bits": [round(r.entropy_bits, 9) for r in records],
        "cross_entropy_bits": [
            None if r.cross_entropy_bits is None else round(r.cross_entropy_bits, 9)
            for r in records
        ],
        "goal_probability": [
            None if r.operator_goal is None else round(r.belief[r.operator_goal], 9)
            for r in records
        ],
    }
