"""The SAPOMDP's generative step compiled for the numba POMCP kernel:
:meth:`SharedAutonomyPOMDP.step <sapomdp.autonomy.model.SharedAutonomyPOMDP.step>` draw for
draw (the operator's input, the grasp, or the arbitrated move clipped to the workspace with its
progress reward, then the goal switch). The ``grasp`` action and request have the index
``len(directions)``.

``data`` is a :class:`SAData`; the known state part ``x`` is the end-effector position, m,
followed under reactive silence by the ``H`` positions before it, oldest first
(``SAState.history``; ``x`` has ``3·(1 + H)`` entries): the operator's press probability then
comes from the motion ``x[3:6] → x[6:9]`` (or ``→ x[0:3]`` when ``H = 1``), as in
:meth:`ReactiveSilence.press_probability
<sapomdp.autonomy.silence.ReactiveSilence.press_probability>`.

The hidden index is the goal, or under adaptive silence (``params[ADAPTIVE] = 1``) the goal
``h mod N`` with an open-loop operator for ``h < N`` (presses with ``input_probability``) and a
reactive one for ``h ≥ N`` (``GoalBelief.hidden_probs``); a goal switch keeps the kind.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from sapomdp.compiled.dynamics import register_dynamics
from sapomdp.compiled.mt19937 import uniform

# Indices into params.
(
    STEP_SIZE,
    REACH_RADIUS,
    GOAL_REWARD,
    WRONG_GOAL_PENALTY,
    STEP_COST,
    PROGRESS_REWARD,
    SWITCH_PROBABILITY,
    INPUT_PROBABILITY,
    INPUT_TEMPERATURE,
    ARBITRATION_WEIGHT,
    SILENCE_TOLERANCE,
    PRESS_WHEN_STALLED,
    PRESS_WHEN_PROGRESSING,
    FINAL_GRASP,
    ADAPTIVE,
) = range(15)
N_PARAMS = 15
SCRATCH_SIZE = 8  # the key utilities of at most 6 operator keys in 3D


class SAData(NamedTuple):
    """The SAPOMDP as arrays."""

    params: NDArray[np.float64]  #: indexed by the constants above
    goals: NDArray[np.float64]  #: goal points (N, 3), m
    directions: NDArray[np.float64]  #: unit displacement per action / input index (A, 3)
    bounds: NDArray[np.float64]  #: workspace box ``[low, high]`` (2, 3), m


@njit(cache=True, error_model="numpy")
def _dist(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    d0, d1, d2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    return math.sqrt((d0 * d0 + d1 * d1) + d2 * d2)


@njit(cache=True, error_model="numpy")
def _dist_at(goal: NDArray[np.float64], x: NDArray[np.float64], at: int) -> float:
    """``_dist(goal, x[at : at + 3])`` without the slice."""
    d0, d1, d2 = x[at] - goal[0], x[at + 1] - goal[1], x[at + 2] - goal[2]
    return math.sqrt((d0 * d0 + d1 * d1) + d2 * d2)


@njit(cache=True, error_model="numpy")
def _press_probability(
    x: NDArray[np.float64], goal: NDArray[np.float64], before: float, params: NDArray[np.float64]
) -> float:
    """``ReactiveSilence.press_probability``: the chance of a press under reactive silence,
    from the motion the operator saw (``x`` holds the position and its history)."""
    if before <= params[REACH_RADIUS]:
        return params[PRESS_WHEN_STALLED]
    end = 6 if x.shape[0] > 6 else 0
    progress = _dist_at(goal, x, 3) - _dist_at(goal, x, end)
    if progress < params[SILENCE_TOLERANCE]:
        return params[PRESS_WHEN_STALLED]
    return params[PRESS_WHEN_PROGRESSING]


@njit(cache=True, error_model="numpy")
def _nearest_within(ee: NDArray[np.float64], goals: NDArray[np.float64], threshold: float) -> int:
    """Index of the nearest goal if within ``threshold`` m of ``ee``, else −1 (squared
    distances to rank, the square root only for the nearest)."""
    best, best_d2 = 0, math.inf
    for i in range(goals.shape[0]):
        d0, d1, d2 = ee[0] - goals[i, 0], ee[1] - goals[i, 1], ee[2] - goals[i, 2]
        d = (d0 * d0 + d1 * d1) + d2 * d2
        if d < best_d2:
            best, best_d2 = i, d
    return best if math.sqrt(best_d2) <= threshold else -1


@njit(cache=True, error_model="numpy")
def _greedy(
    ee: NDArray[np.float64], goal: NDArray[np.float64], dirs: NDArray[np.float64], step: float
) -> int:
    best, best_d = 0, math.inf
    for a in range(dirs.shape[0]):
        d0 = (ee[0] + step * dirs[a, 0]) - goal[0]
        d1 = (ee[1] + step * dirs[a, 1]) - goal[1]
        d2 = (ee[2] + step * dirs[a, 2]) - goal[2]
        d = (d0 * d0 + d1 * d1) + d2 * d2
        if d < best_d:
            best, best_d = a, d
    return best


@njit(cache=True, error_model="numpy")
def _sa_input(
    ee: NDArray[np.float64],
    goal: NDArray[np.float64],
    before: float,
    dirs: NDArray[np.float64],
    params: NDArray[np.float64],
    scratch: NDArray[np.float64],
    press: float,
    rng: NDArray[np.uint32],
) -> int:
    """The operator's key: ``SharedAutonomyPOMDP.sample_input`` (``key_log_probs`` + choice).
    ``before`` is the distance from ``ee`` to ``goal``, m; ``press`` the chance of an input.

    The key probabilities are ``exp(u − peak) / Σ exp(u − peak)`` rather than the reference's
    ``exp(u − log Z)``; the two differ in the last bits only (as NumPy's and libm's ``exp``
    already do), which moves a choice only if the uniform lands within an ulp of a boundary.
    """
    if uniform(rng) >= press:
        return 0
    if before <= params[REACH_RADIUS]:
        return dirs.shape[0]  # at the goal: the grasp request
    step, temp = params[STEP_SIZE], params[INPUT_TEMPERATURE]
    n_keys = dirs.shape[0] - 1
    peak = -math.inf
    for k in range(n_keys):
        d0 = goal[0] - (ee[0] + step * dirs[k + 1, 0])
        d1 = goal[1] - (ee[1] + step * dirs[k + 1, 1])
        d2 = goal[2] - (ee[2] + step * dirs[k + 1, 2])
        utility = -(step + math.sqrt((d0 * d0 + d1 * d1) + d2 * d2) - before) / temp
        scratch[k] = utility
        peak = max(peak, utility)
    total = 0.0
    for k in range(n_keys):
        total += math.exp(scratch[k] - peak)
        scratch[k] = total
    target = uniform(rng) * total
    key = 0
    while key < n_keys - 1 and scratch[key] <= target:
        key += 1
    return 1 + key


@njit(cache=True, error_model="numpy")
def _step(
    data: Any,
    ee: NDArray[np.float64],
    hidden: int,
    action: int,
    ee_out: NDArray[np.float64],
    scratch: NDArray[np.float64],
    rng: NDArray[np.uint32],
) -> tuple[int, int, float, bool]:
    """One generative step; writes the next position (and history) into ``ee_out``.

    Returns ``(next goal, observation, reward, terminal)``.
    """
    params, goals, dirs, bounds = data
    grasp = dirs.shape[0]
    n = goals.shape[0]
    goal_index = hidden % n  # the kind (adaptive silence) is hidden // n
    goal = goals[goal_index]
    before = _dist(goal, ee)
    n_x = ee.shape[0]
    press = params[INPUT_PROBABILITY]
    if n_x > 3 and (params[ADAPTIVE] == 0.0 or hidden >= n):
        press = _press_probability(ee, goal, before, params)
    key = _sa_input(ee, goal, before, dirs, params, scratch, press, rng)
    if key == grasp or (action == grasp and (key == 0 or params[FINAL_GRASP] != 0.0)):
        target = _nearest_within(ee, goals, params[REACH_RADIUS])
        if target >= 0:
            ee_out[:] = ee
            if target == goal_index:
                return hidden, key, params[GOAL_REWARD], True
            return hidden, key, -params[WRONG_GOAL_PENALTY], True
    move_key = 0 if key == grasp else key
    move = 0 if action == grasp else action
    step, w = params[STEP_SIZE], params[ARBITRATION_WEIGHT]
    for j in range(3):
        if move_key == 0:
            command = step * dirs[move, j]
        else:
            command = step * ((1.0 - w) * dirs[move_key, j] + w * dirs[move, j])
        ee_out[j] = min(max(ee[j] + command, bounds[0, j]), bounds[1, j])
    if n_x > 3:  # the history moves on: oldest dropped, the position left appended
        for j in range(3, n_x - 3):
            ee_out[j] = ee[j + 3]
        for j in range(3):
            ee_out[n_x - 3 + j] = ee[j]
    progress = before - _dist(goal, ee_out)
    reward = params[PROGRESS_REWARD] * progress - params[STEP_COST]
    nxt = hidden
    if n > 1 and uniform(rng) < params[SWITCH_PROBABILITY]:
        nxt = (hidden - goal_index) + (goal_index + 1 + int(uniform(rng) * (n - 1))) % n
    return nxt, key, reward, False


@njit(cache=True, error_model="numpy")
def _rollout_action(
    data: Any, ee: NDArray[np.float64], hidden: int, rng: NDArray[np.uint32]
) -> int:
    """``grasp`` at the state's goal, else greedy toward it
    (``SharedAutonomyPOMDP.rollout_action``)."""
    params, goals, dirs, _ = data
    goal = goals[hidden % goals.shape[0]]
    if _dist(goal, ee) <= params[REACH_RADIUS]:
        return dirs.shape[0]
    return _greedy(ee, goal, dirs, params[STEP_SIZE])


@njit(cache=True, error_model="numpy")
def _is_terminal(data: Any, ee: NDArray[np.float64]) -> bool:
    return False  # episodes end with the grasp transition, never in a state


register_dynamics(SAData, _step, _rollout_action, _is_terminal)
