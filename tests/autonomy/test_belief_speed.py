"""The optimised intent likelihood and goal-belief prediction against their plain NumPy forms.

``key_log_probs`` must be bit-for-bit the NumPy expression; the prediction step is the former
``logaddexp`` form bit for bit up to 256 goals and matches it to rounding beyond (shifted linear
space).
"""

from __future__ import annotations

import numpy as np
import pytest

from sapomdp.autonomy.belief import GoalBelief, GoalBeliefUpdater
from sapomdp.autonomy.geometry import directions
from sapomdp.autonomy.likelihood import ProgressLikelihood, key_log_prob, key_log_probs
from sapomdp.config import Space
from sapomdp.core.belief import CategoricalBelief, log_normalize

DIRS = directions(Space.THREE_D)


def numpy_key_log_probs(
    ee: np.ndarray, goals: np.ndarray, dirs: np.ndarray, step: float, temperature: float
) -> np.ndarray:
    """The row-wise NumPy form the compiled version must reproduce exactly."""
    before = np.sqrt(np.sum((goals - ee) ** 2, axis=1))
    after = ee[None, None, :] + step * dirs[None, 1:, :]
    cost_to_go = np.sqrt(np.sum((goals[:, None, :] - after) ** 2, axis=2))
    utility = -(step + cost_to_go - before[:, None]) / temperature
    peak = utility.max(axis=1, keepdims=True)
    log_z = peak + np.log(np.sum(np.exp(utility - peak), axis=1, keepdims=True))
    return utility - log_z


def logaddexp_predict(log_joint: np.ndarray, eps: float) -> np.ndarray:
    """The prediction step written with ``np.logaddexp`` (the former implementation)."""
    n = log_joint.shape[1]
    with np.errstate(divide="ignore"):
        mass = np.logaddexp.reduce(log_joint, axis=1, keepdims=True)
        moved = np.log(eps / (n - 1)) + mass
        if eps * n >= n - 1:  # no share of b itself is kept: mix in linear space
            mixed = (1 - eps * n / (n - 1)) * np.exp(log_joint) + np.exp(moved)
            return np.log(np.maximum(mixed, 0.0))
        return np.logaddexp(np.log1p(-eps * n / (n - 1)) + log_joint, moved)


@pytest.mark.parametrize("n_goals", [1, 3, 100, 5000])
@pytest.mark.parametrize("space", [Space.TWO_D, Space.THREE_D])
def test_key_log_probs_are_bit_identical_to_numpy(n_goals: int, space: Space) -> None:
    rng = np.random.default_rng(n_goals)
    dirs = directions(space)
    for _ in range(5):
        ee, goals = rng.uniform(0, 1, 3), rng.uniform(0, 1, (n_goals, 3))
        beta = float(rng.uniform(0.002, 0.5))
        expected = numpy_key_log_probs(ee, goals, dirs, 0.01, beta)
        table = key_log_probs(ee, goals, dirs, 0.01, beta)
        assert np.array_equal(table, expected)
        key = int(rng.integers(1, len(dirs)))
        assert np.array_equal(key_log_prob(ee, goals, dirs, 0.01, beta, key), expected[:, key - 1])


@pytest.mark.parametrize("eps", [0.001, 0.2, 0.9])
@pytest.mark.parametrize("n_goals", [2, 3, 10_000])
def test_prediction_matches_logaddexp_to_rounding(eps: float, n_goals: int) -> None:
    rng = np.random.default_rng(7)
    updater = GoalBeliefUpdater(ProgressLikelihood(0.01, 0.01, DIRS), eps, 6)
    for inconsistent_mass in (0.3, 0.0):
        joint = np.log(rng.dirichlet(np.full(2 * n_goals, 0.3))).reshape(2, n_goals)
        joint[0, 0] = -np.inf
        if inconsistent_mass == 0.0:
            joint[1] = -np.inf  # a mode with no mass must stay at −inf
        joint = log_normalize(joint.ravel()).reshape(2, n_goals)
        got = updater._predict(joint)
        expected = logaddexp_predict(joint, eps)
        assert np.array_equal(np.isneginf(got), np.isneginf(expected))
        finite = np.isfinite(expected)
        np.testing.assert_allclose(got[finite], expected[finite], rtol=0, atol=1e-12)


def test_updated_beliefs_track_the_logaddexp_filter() -> None:
    rng = np.random.default_rng(3)
    n = 10_000
    goals = rng.uniform([0.3, -0.5, 0.8], [0.9, 0.5, 0.9], (n, 3))
    likelihood = ProgressLikelihood(0.01, 0.01, DIRS)
    updater = GoalBeliefUpdater(likelihood, 0.001, 6)
    names = tuple(f"g{i}" for i in range(n))
    belief = GoalBelief.from_prior(
        np.array([0.5, 0, 1.0]), CategoricalBelief.uniform(n), names, goals, 0.1
    )
    reference = belief.log_joint
    for _ in range(20):
        key = int(rng.integers(7))
        ee_after = belief.ee + 0.01 * DIRS[key]
        loglik = likelihood.log_likelihood(belief.ee, ee_after, key, goals)
        random_key = -np.log(6) if key else 0.0
        joint = reference + np.stack([loglik, np.full(n, random_key)])
        reference = logaddexp_predict(log_normalize(joint.ravel()).reshape(2, n), 0.001)
        belief = updater.update(belief, ee_after, key)
        np.testing.assert_allclose(belief.log_joint, reference, rtol=0, atol=1e-11)


def test_few_goal_updates_are_bit_identical_to_the_logaddexp_filter() -> None:
    rng = np.random.default_rng(5)
    goals = rng.uniform(0, 1, (3, 3))
    likelihood = ProgressLikelihood(0.01, 0.01, DIRS)
    updater = GoalBeliefUpdater(likelihood, 0.001, 6)
    prior = CategoricalBelief.from_probs([0.6, 0.2, 0.2])
    belief = GoalBelief.from_prior(np.array([0.5, 0, 1.0]), prior, ("a", "b", "c"), goals, 0.1)
    reference = belief.log_joint
    for _ in range(50):
        key = int(rng.integers(7))
        ee_after = belief.ee + 0.01 * DIRS[key]
        loglik = numpy_key_log_probs(belief.ee, goals, DIRS, 0.01, 0.01)[:, key - 1]
        step = np.stack([loglik, np.full(3, -np.log(6))]) if key else np.zeros((2, 3))
        reference = logaddexp_predict(
            log_normalize((reference + step).ravel()).reshape(2, 3), 0.001
        )
        belief = updater.update(belief, ee_after, key)
        assert np.array_equal(belief.log_joint, reference)
