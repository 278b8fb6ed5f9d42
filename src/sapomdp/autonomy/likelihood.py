"""Intent likelihoods: how probable the operator's input is under each candidate goal.

Both return log-likelihoods over goals for one step, finite for every goal, so the exact belief
update (:meth:`CategoricalBelief.updated`) never produces NaN or loses a goal for good.

- :class:`SeedLikelihood` — the paper's update (§III-A): ``log L_i = −C_i / β`` with
  ``C_i = ‖r_{t+1} − r_t‖ + ‖p_i − r_{t+1}‖`` on the *achieved* end-effector motion. The first
  term is common to all goals, so it ranks goals by proximity of the new position.
- :class:`ProgressLikelihood` — noisy-rational progress (Dragan & Srinivasa 2013; Javdani et al.
  2015's ``Q − V`` form): for input direction ``u`` at position ``x``,
  ``log P(u | g) = −β⁻¹ (c(u) + V_g(x + s u) − V_g(x)) − log Z_g(x)``, ``V_g`` the straight-line
  cost-to-go, ``c(u) = s`` the step length, ``Z_g`` summing over every key.

A grasp request (:func:`grasp_request_log_likelihood`) is strong evidence for the object
nearest the gripper: ``log P(grasp | g) = 0`` for that object and ``log GRASP_MISTAKE`` for the
others, when an object is within the goal threshold; out of reach it carries none.

Steps where the operator presses nothing carry no evidence about the goal under either model
(``P(none | g)`` is the same for every goal): the motion on such steps is the robot's own and
would otherwise confirm whatever the robot already believed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from sapomdp.autonomy.geometry import FloatArray, reached_index

#: goals per block: the (K, block) temporaries stay small (under glibc's 128 KiB mmap
#: threshold) and cache-resident, instead of fresh page-faulted arrays on every update
_BLOCK = 2048


def _key_log_probs_block(
    ee: FloatArray, goals: FloatArray, dirs: FloatArray, step: float, temperature: float
) -> FloatArray:
    """:func:`key_log_probs` of at most ``_BLOCK`` goals, key-major: shape (K, n)."""
    # imported here: numba loads only when a likelihood is first evaluated, not at CLI start-up
    from sapomdp.autonomy.kernels import column_sums, key_utilities

    utility, shifted, peak = key_utilities(
        ee, np.ascontiguousarray(goals.T), dirs, float(step), float(temperature)
    )  # (K, n), (K, n), (n,)
    log_z = peak + np.log(column_sums(np.exp(shifted, out=shifted)))
    return np.subtract(utility, log_z, out=utility)


def key_log_probs(
    ee: FloatArray, goals: FloatArray, dirs: FloatArray, step: float, temperature: float
) -> FloatArray:
    """``log P(key | goal)`` for every key (rows: goals, columns: keys 1..K), given a key is
    pressed, under the noisy-rational progress model. Shape (N, K).

    The utilities ``u = −(s + ‖g − (x + s·u)‖ − ‖g − x‖) / β`` are compiled
    (:mod:`sapomdp.autonomy.kernels`: the same IEEE operations in the same order as the NumPy
    form ``-(s + sqrt(sum((g − x − s·u)², axis=−1)) − ‖g − x‖) / β``, keys summed 1..K),
    ``exp`` and ``log`` stay in NumPy, so the numbers are identical to that expression's.
    """
    ee = np.asarray(ee, dtype=np.float64)
    goals = np.asarray(goals, dtype=np.float64)
    dirs = np.ascontiguousarray(dirs, dtype=np.float64)
    if len(goals) <= _BLOCK:
        return _key_log_probs_block(ee, goals, dirs, step, temperature).T
    out = np.empty((len(dirs) - 1, len(goals)))
    for lo in range(0, len(goals), _BLOCK):
        hi = lo + _BLOCK
        out[:, lo:hi] = _key_log_probs_block(ee, goals[lo:hi], dirs, step, temperature)
    return out.T


def key_log_prob(
    ee: FloatArray,
    goals: FloatArray,
    dirs: FloatArray,
    step: float,
    temperature: float,
    key: int,
) -> FloatArray:
    """``key_log_probs(...)[:, key − 1]``: the log-probability of pressing ``key`` (1..K)
    under each goal, shape (N,), without building the whole table."""
    ee = np.asarray(ee, dtype=np.float64)
    goals = np.asarray(goals, dtype=np.float64)
    dirs = np.ascontiguousarray(dirs, dtype=np.float64)
    out = np.empty(len(goals))
    for lo in range(0, len(goals), _BLOCK):
        hi = lo + _BLOCK
        out[lo:hi] = _key_log_probs_block(ee, goals[lo:hi], dirs, step, temperature)[key - 1]
    return out


#: Probability that an operator requests a grasp over an object that is not their goal.
GRASP_MISTAKE = 1e-3


def grasp_request_log_likelihood(ee: FloatArray, goals: FloatArray, threshold: float) -> FloatArray:
    """``log P(grasp request | g)`` for every goal (N,): 0 for the goal point nearest ``ee`` if
    it lies within ``threshold`` m, ``log GRASP_MISTAKE`` for the others; all 0 (no
    evidence) when no goal point is within reach."""
    out = np.zeros(len(goals))
    nearest = reached_index(np.asarray(ee), np.asarray(goals), threshold)
    if nearest is not None:
        out[:] = np.log(GRASP_MISTAKE)
        out[nearest] = 0.0
    return out


class IntentLikelihood(Protocol):
    def log_likelihood(
        self, ee_before: FloatArray, ee_after: FloatArray, operator_input: int, goals: FloatArray
    ) -> FloatArray:
        """Log-likelihood of this step's evidence under each goal, shape (N,), finite."""
        ...


@dataclass(frozen=True)
class SeedLikelihood:
    """The paper's Boltzmann update on achieved motion. ``temperature`` β in m."""

    temperature: float

    def log_likelihood(
        self, ee_before: FloatArray, ee_after: FloatArray, operator_input: int, goals: FloatArray
    ) -> FloatArray:
        if operator_input == 0:
            return np.zeros(len(goals))
        cost = np.linalg.norm(ee_after - ee_before) + np.sqrt(
            np.sum((goals - ee_after) ** 2, axis=1)
        )
        return -(cost - cost.min()) / self.temperature  # shift: same posterior, no overflow


@dataclass(frozen=True)
class ProgressLikelihood:
    """Noisy-rational progress toward each goal. ``temperature`` β and ``step`` in m."""

    temperature: float
    step: float
    directions: FloatArray

    def log_likelihood(
        self, ee_before: FloatArray, ee_after: FloatArray, operator_input: int, goals: FloatArray
    ) -> FloatArray:
        if operator_input == 0:
            return np.zeros(len(goals))
        return key_log_prob(
            ee_before, goals, self.directions, self.step, self.temperature, operator_input
        )
