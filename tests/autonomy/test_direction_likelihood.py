"""The continuous progress likelihood: keys as the special case (bit for bit), the sphere's
exact normaliser and the circle's fixed quadrature against scipy's adaptive quadrature,
normalised and finite densities, and diagonal evidence between its two keys."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

from sapomdp.autonomy.belief import GoalBelief, GoalBeliefUpdater
from sapomdp.autonomy.direction_likelihood import (
    RANDOM_DIRECTION_LOG_DENSITY,
    DirectionLikelihood,
    circle_log_normaliser,
    direction_utilities,
    set_log_probs,
    sphere_log_normaliser,
)
from sapomdp.autonomy.geometry import directions
from sapomdp.autonomy.likelihood import ProgressLikelihood, key_log_prob
from sapomdp.config import Space
from sapomdp.core.belief import CategoricalBelief

DIRS = directions(Space.THREE_D)
#: The default scene: end-effector start and the goal points (object + 5 cm), m.
EE_START = np.array([0.50, 0.0, 1.00])
GOALS = np.array([[0.62, -0.15, 0.88], [0.48, 0.20, 0.86], [0.70, 0.16, 0.88]])

coordinate = st.floats(-1.0, 1.0, allow_nan=False)
point = st.tuples(coordinate, coordinate, coordinate)


@settings(max_examples=60, deadline=None)
@given(point, st.lists(point, min_size=1, max_size=8), st.floats(1e-3, 0.1), st.integers(1, 6))
def test_keys_as_the_choice_set_are_todays_key_likelihood_bit_for_bit(
    ee: tuple[float, float, float],
    goals: list[tuple[float, float, float]],
    beta: float,
    key: int,
) -> None:
    g = np.array(goals)
    general = set_log_probs(np.array(ee), g, DIRS[key : key + 1], 0.01, beta, DIRS[1:])
    np.testing.assert_array_equal(general, key_log_prob(np.array(ee), g, DIRS, 0.01, beta, key))


def _quad_sphere(s: float, beta: float, d: float) -> float:
    """``log ½∫₋₁¹ exp U(c) dc`` by adaptive quadrature."""

    def f(c: float) -> float:
        return 0.5 * math.exp(-(s + math.sqrt(max(d * d + s * s - 2 * s * d * c, 0.0)) - d) / beta)

    return math.log(integrate.quad(f, -1, 1, epsabs=0, epsrel=1e-13, limit=400)[0])


def _quad_circle(s: float, beta: float, d: float) -> float:
    """``log π⁻¹∫₀^π exp U(θ) dθ`` by adaptive quadrature (breakpoints near the kink)."""

    def f(t: float) -> float:
        r = math.sqrt(max(d * d + s * s - 2 * s * d * math.cos(t), 0.0))
        return math.exp(-(s + r - d) / beta) / math.pi

    value = integrate.quad(
        f, 0, math.pi, epsabs=0, epsrel=1e-13, limit=1000, points=[1e-6, 1e-4, 1e-2]
    )
    return math.log(value[0])


#: (s/β, distance to the goal / s): far, near, exactly one step away (the kink), inside a step.
CASES = [(r, q) for r in (0.01, 0.1, 1.0, 10.0, 100.0) for q in (100.0, 5.0, 1.01, 1.0, 0.99, 0.5)]


@pytest.mark.parametrize(("ratio", "reach"), CASES)
def test_sphere_normaliser_is_exact(ratio: float, reach: float) -> None:
    s = 0.01
    beta, d = s / ratio, reach * s
    exact = sphere_log_normaliser(np.zeros(3), np.array([[d, 0.0, 0.0]]), s, beta)[0]
    assert exact == pytest.approx(_quad_sphere(s, beta, d), rel=1e-11, abs=1e-11)


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")  # quad at its limit
@pytest.mark.parametrize(("ratio", "reach"), CASES)
def test_circle_normaliser_is_within_1e_10(ratio: float, reach: float) -> None:
    s = 0.01
    beta, d = s / ratio, reach * s
    fixed = circle_log_normaliser(np.zeros(3), np.array([[d, 0.0, 0.0]]), s, beta)[0]
    # log Z to 1e-10 absolute is Z to 1e-10 relative
    assert fixed == pytest.approx(_quad_circle(s, beta, d), rel=0, abs=1e-10)


def test_at_the_goal_every_direction_is_equally_likely() -> None:
    lik = DirectionLikelihood(0.01, 0.01, Space.THREE_D)
    logp = lik.log_likelihood(np.zeros(3), np.array([0.0, 0.0, 1.0]), 1.0, np.zeros((1, 3)))
    assert logp[0] == pytest.approx(0.0, abs=1e-12)


def _fibonacci_sphere(n: int) -> np.ndarray:
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    phi = math.pi * (1 + math.sqrt(5)) * i
    r = np.sqrt(1 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


@settings(max_examples=40, deadline=None)
@given(
    point,
    st.lists(point, min_size=1, max_size=5),
    st.floats(0.003, 0.1),
    st.floats(0.01, 1.0),
    st.sampled_from([Space.TWO_D, Space.THREE_D]),
)
def test_densities_are_finite_and_normalised_over_the_directions(
    ee: tuple[float, float, float],
    goals: list[tuple[float, float, float]],
    beta: float,
    fraction: float,
    space: Space,
) -> None:
    lik = DirectionLikelihood(beta, 0.01, space)
    g = np.array(goals)
    x = np.array(ee)
    if space is Space.TWO_D:
        g[:, 2] = x[2]  # 2D goal points lie in the end effector's plane
        angles = 2 * np.pi * (np.arange(4000) + 0.5) / 4000
        us = np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=1)
    else:
        us = _fibonacci_sphere(20000)
    # All the directions at once: the likelihood's own utilities and normaliser (one call per
    # direction was 20 000 calls per example), checked bit for bit against the public
    # per-direction log_likelihood on every 100th direction.
    s = float(fraction) * lik.step
    normaliser = circle_log_normaliser if space is Space.TWO_D else sphere_log_normaliser
    beta_ = lik.temperature
    logp = (direction_utilities(x, g, us, s, beta_) - normaliser(x, g, s, beta_)[:, None]).T
    every = us[::100]
    one_by_one = np.array([lik.log_likelihood(x, u, fraction, g) for u in every])
    np.testing.assert_array_equal(one_by_one, logp[::100])  # (M, N)
    assert np.isfinite(logp).all()
    # the mean density over evenly spread directions is the integral over σ: 1
    np.testing.assert_allclose(np.exp(logp).mean(axis=0), 1.0, rtol=2e-3)


def _posterior(goals: np.ndarray, loglik: np.ndarray, random_loglik: float) -> np.ndarray:
    names = tuple(f"g{i}" for i in range(len(goals)))
    belief = GoalBelief.from_prior(
        EE_START, CategoricalBelief.uniform(len(goals)), names, goals, 0.1
    )
    updater = GoalBeliefUpdater(ProgressLikelihood(0.01, 0.01, DIRS), 0.001, n_keys=6)
    return updater.update_with_evidence(belief, EE_START, loglik, random_loglik).probs


def _beliefs(goals: np.ndarray) -> dict[str, np.ndarray]:
    """Posteriors after one full-speed stick push (+x, +y, the diagonal) and one key press."""
    lik = DirectionLikelihood(0.01, 0.01, Space.THREE_D)
    diagonal = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    out = {
        name: _posterior(
            goals, lik.log_likelihood(EE_START, u, 1.0, goals), RANDOM_DIRECTION_LOG_DENSITY
        )
        for name, u in (("+x", DIRS[1]), ("+y", DIRS[3]), ("diagonal", diagonal))
    }
    for name, k in (("key +x", 1), ("key +y", 3)):
        loglik = key_log_prob(EE_START, goals, DIRS, 0.01, 0.01, k)
        out[name] = _posterior(goals, loglik, -math.log(6))
    return out


def test_a_diagonal_stick_is_evidence_between_its_two_keys() -> None:
    # objects 30 cm along +x, along +y, and behind (-x): the diagonal cannot tell the first two
    goals = EE_START + np.array([[0.3, 0.0, 0.0], [0.0, 0.3, 0.0], [-0.3, 0.0, 0.0]])
    b = _beliefs(goals)
    for lo, hi in (("+x", "+y"), ("key +x", "key +y")):
        low, high = np.minimum(b[lo], b[hi]), np.maximum(b[lo], b[hi])
        assert (low < b["diagonal"]).all() and (b["diagonal"] < high).all()
    assert b["diagonal"][0] == pytest.approx(b["diagonal"][1], rel=1e-12)


def test_a_diagonal_stick_toward_the_lemon_favours_it_more_than_either_key() -> None:
    # the default scene: the lemon lies up and to the left (+x, +y) of the start
    b = _beliefs(GOALS)
    lemon = 2
    assert int(np.argmax(b["diagonal"])) == lemon
    assert b["diagonal"][lemon] > max(b["+x"][lemon], b["+y"][lemon], b["key +x"][lemon])


def test_utilities_are_the_key_kernel_s() -> None:
    table = direction_utilities(EE_START, GOALS, DIRS[1:], 0.01, 0.01)
    expected = -(0.01 + np.linalg.norm(GOALS[:, None] - (EE_START + 0.01 * DIRS[1:]), axis=-1))
    expected = (expected + np.linalg.norm(GOALS - EE_START, axis=1)[:, None]) / 0.01
    np.testing.assert_allclose(table, expected, rtol=1e-12)


unit_speed = st.floats(0.0, 0.3)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(unit_speed, unit_speed, unit_speed), min_size=1, max_size=40),
    st.floats(1e-3, 0.5),
    st.sampled_from([Space.TWO_D, Space.THREE_D]),
)
def test_random_continuous_commands_keep_the_belief_finite_and_normalised(
    commands: list[tuple[float, float, float]], beta: float, space: Space
) -> None:
    lik = DirectionLikelihood(beta, 0.01, space)
    updater = GoalBeliefUpdater(ProgressLikelihood(beta, 0.01, DIRS), 0.001, n_keys=6)
    goals = GOALS.copy()
    if space is Space.TWO_D:
        goals[:, 2] = EE_START[2]
    belief = GoalBelief.from_prior(
        EE_START, CategoricalBelief.uniform(3), ("bowl", "spoon", "lemon"), goals, 0.1
    )
    for raw in commands:
        v = np.array(raw) - 0.15  # every direction, some beyond full speed, some zero
        if space is Space.TWO_D:
            v[2] = 0.0
        speed = float(np.linalg.norm(v))
        if speed == 0.0:
            continue
        fraction = min(1.0, speed * 0.1 / 0.01)
        loglik = lik.log_likelihood(belief.ee, v / speed, fraction, belief.positions)
        assert np.isfinite(loglik).all()
        ee_after = belief.ee + 0.01 * fraction * v / speed
        belief = updater.update_with_evidence(
            belief, ee_after, loglik, RANDOM_DIRECTION_LOG_DENSITY
        )
    assert np.isfinite(belief.log_joint).all()
    p = belief.probs
    assert p.sum() == pytest.approx(1.0) and (p > 0).all()
