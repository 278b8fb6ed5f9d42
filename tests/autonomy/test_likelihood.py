from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sapomdp.autonomy.belief import GoalBelief, GoalBeliefUpdater
from sapomdp.autonomy.geometry import directions
from sapomdp.autonomy.likelihood import ProgressLikelihood, SeedLikelihood, key_log_probs
from sapomdp.config import Space
from sapomdp.core.belief import CategoricalBelief

GOALS = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
DIRS = directions(Space.THREE_D)


def test_seed_likelihood_matches_paper_formula() -> None:
    before, after = np.zeros(3), np.array([0.01, 0.0, 0.0])
    loglik = SeedLikelihood(0.01).log_likelihood(before, after, 1, GOALS)
    c = [0.01 + 0.99, 0.01 + math.sqrt(0.01**2 + 1.0)]
    posterior = CategoricalBelief.uniform(2).updated(loglik).probs
    w = np.exp(-np.array(c) / 0.01)
    np.testing.assert_allclose(posterior, w / w.sum(), rtol=1e-9)


def test_progress_likelihood_matches_hand_computation() -> None:
    beta, step = 0.01, 0.01
    loglik = ProgressLikelihood(beta, step, DIRS).log_likelihood(
        np.zeros(3), np.zeros(3), 1, GOALS[:1]
    )
    # goal at +x, distance 1: utilities -(step + V(x+su) - V(x)) / beta for the 6 keys
    after = np.array(
        [[0.01, 0, 0], [-0.01, 0, 0], [0, 0.01, 0], [0, -0.01, 0], [0, 0, 0.01], [0, 0, -0.01]]
    )
    u = -(step + np.linalg.norm(GOALS[0] - after, axis=1) - 1.0) / beta
    expected = u[0] - math.log(np.exp(u).sum())
    assert loglik[0] == pytest.approx(expected, rel=1e-12)


def test_no_input_carries_no_evidence() -> None:
    for lik in (SeedLikelihood(0.01), ProgressLikelihood(0.01, 0.01, DIRS)):
        np.testing.assert_array_equal(
            lik.log_likelihood(np.zeros(3), np.ones(3) * 0.01, 0, GOALS), np.zeros(2)
        )


def test_key_probabilities_normalise_per_goal() -> None:
    logp = key_log_probs(np.zeros(3), GOALS, DIRS, 0.01, 0.01)
    np.testing.assert_allclose(np.exp(logp).sum(axis=1), 1.0)
    assert int(np.argmax(logp[0])) == 0 and int(np.argmax(logp[1])) == 2  # +x, +y


def _belief(n: int, p_incons: float = 0.0) -> GoalBelief:
    extra = np.tile([0.0, -1.0, 0.0], (max(0, n - 2), 1))
    goals = np.vstack([GOALS, extra])[:n]
    return GoalBelief.from_prior(
        np.zeros(3),
        CategoricalBelief.uniform(n),
        tuple(f"g{i}" for i in range(n)),
        goals,
        p_incons,
    )


@pytest.mark.parametrize(
    "likelihood", [SeedLikelihood(0.01), ProgressLikelihood(0.01, 0.01, DIRS)], ids=str
)
def test_million_updates_stay_finite_and_normalised(likelihood: object) -> None:
    updater = GoalBeliefUpdater(likelihood, 0.001, n_keys=6)  # type: ignore[arg-type]
    belief = _belief(3, 0.1)
    ee_after = np.array([0.01, 0.0, 0.0])
    loglik = likelihood.log_likelihood(belief.ee, ee_after, 1, belief.positions)  # type: ignore[attr-defined]
    # the updater's arithmetic, repeated 10^6 times on the same evidence (toward goal 0)
    step = np.stack([loglik, np.full_like(loglik, -np.log(6))])
    joint = belief.log_joint
    for _ in range(1_000_000):
        joint = updater._predict(_normalise(joint + step))
    assert np.isfinite(joint).all()
    assert np.exp(joint).sum() == pytest.approx(1.0, abs=1e-9)
    # a goal driven toward zero keeps the switch floor ε/(N−1)·(mode mass)
    assert np.exp(np.logaddexp(joint[0], joint[1]))[1] >= 0.0005 * 0.999


def _normalise(joint: np.ndarray) -> np.ndarray:
    flat = joint.ravel()
    peak = flat.max()
    return joint - (peak + np.log(np.exp(flat - peak).sum()))


def test_goal_driven_near_zero_recovers_when_operator_turns_to_it() -> None:
    updater = GoalBeliefUpdater(ProgressLikelihood(0.01, 0.01, DIRS), 0.001, n_keys=6)
    belief = _belief(2, 0.1)
    for _ in range(2000):  # presses toward goal 0 (+x)
        belief = updater.update(belief, belief.ee, 1)
    assert belief.probs[1] < 2e-3  # at the switch floor ε/(N−1) = 1e-3, plus evidence
    presses = 0
    while belief.probs[1] < 0.9:
        belief = updater.update(belief, belief.ee, 3)  # +y: toward goal 1
        presses += 1
        assert presses < 50
    assert belief.probs[1] >= 0.9


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.integers(0, 6), min_size=1, max_size=60),
    st.floats(1e-4, 1.0),
    st.sampled_from(["seed", "progress"]),
)
def test_random_input_sequences_keep_belief_valid(
    inputs: list[int], beta: float, kind: str
) -> None:
    lik = SeedLikelihood(beta) if kind == "seed" else ProgressLikelihood(beta, 0.01, DIRS)
    updater = GoalBeliefUpdater(lik, 0.001, n_keys=6)
    belief = _belief(3, 0.1 if kind == "progress" else 0.0)
    for u in inputs:
        belief = updater.update(belief, belief.ee + 0.01 * DIRS[u], u)
    p = belief.probs
    assert np.isfinite(p).all() and p.sum() == pytest.approx(1.0) and (p > 0).all()
