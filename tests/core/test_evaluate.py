from __future__ import annotations

import numpy as np
import pytest

from sapomdp.core.evaluate import control_variate_estimate, evaluate, student_t_interval
from sapomdp.core.tabular import DiscreteUpdater, TabularPOMDP
from sapomdp.solvers.baseline import FixedActionPolicy

GAMMA, HORIZON = 0.9, 10


def _coin_chain() -> TabularPOMDP:
    """Two states visited uniformly at random every step; state 0 pays 1, state 1 pays 0.
    The expected discounted return over HORIZON steps is 0.5 (1 − γ^H) / (1 − γ)."""
    return TabularPOMDP.from_arrays(
        np.full((1, 2, 2), 0.5), np.ones((1, 2, 1)), [[1.0, 0.0]], GAMMA
    )


def test_confidence_interval_covers_the_known_value_about_95_percent() -> None:
    model = _coin_chain()
    truth = 0.5 * (1 - GAMMA**HORIZON) / (1 - GAMMA)
    policy, updater, b0 = FixedActionPolicy(0), DiscreteUpdater(model), model.initial_belief()
    trials = 200
    covered = 0
    for seed in range(trials):
        result = evaluate(model, policy, updater, b0, runs=10, seed=seed, max_steps=HORIZON)
        lo, hi = result.interval
        covered += lo <= truth <= hi
    # Binomial(200, 0.95) lies in [180, 198] with probability > 0.999.
    assert 180 <= covered <= 198


def test_runs_are_seeded_independently_of_the_run_count() -> None:
    model = _coin_chain()
    args = (model, FixedActionPolicy(0), DiscreteUpdater(model), model.initial_belief())
    few = evaluate(*args, runs=5, seed=7, max_steps=HORIZON)
    many = evaluate(*args, runs=8, seed=7, max_steps=HORIZON)
    assert many.returns[:5] == few.returns
    assert evaluate(*args, runs=5, seed=8, max_steps=HORIZON).returns != few.returns


def test_student_t_interval() -> None:
    mean, half, sd = student_t_interval(np.array([1.0, 2.0, 3.0]))
    assert mean == 2.0 and sd == 1.0
    assert half == pytest.approx(4.302652729911275 / np.sqrt(3))
    assert student_t_interval(np.array([5.0]))[1] == float("inf")
    with pytest.raises(ValueError):
        evaluate(
            model := _coin_chain(),
            FixedActionPolicy(0),
            DiscreteUpdater(model),
            model.initial_belief(),
            runs=0,
            seed=0,
            max_steps=1,
        )


def test_control_variate_removes_the_spread_of_the_start_state() -> None:
    # The start state decides the first reward (1 in state 0), a control with E[X] = 0.5.
    model = _coin_chain()
    truth = 0.5 * (1 - GAMMA**HORIZON) / (1 - GAMMA)
    policy, updater, b0 = FixedActionPolicy(0), DiscreteUpdater(model), model.initial_belief()
    covered, trials = 0, 200
    plain_widths, adjusted_widths = [], []
    for seed in range(trials):
        result = evaluate(model, policy, updater, b0, runs=10, seed=seed, max_steps=HORIZON)
        controls = np.array([1.0 if s == 0 else 0.0 for s in result.initial_states])
        adjusted = control_variate_estimate(np.array(result.returns), controls, 0.5)
        if adjusted is None:  # all ten starts alike
            continue
        lo, hi = adjusted.interval
        covered += lo <= truth <= hi
        plain_widths.append(result.ci95)
        adjusted_widths.append(adjusted.ci95)
    assert 0.88 * trials <= covered <= trials
    # the first reward is a fifth of the return's variance: intervals ≈ 10 % narrower
    assert np.mean(adjusted_widths) < 0.95 * np.mean(plain_widths)


def test_control_variate_is_exact_for_a_linear_return_and_refuses_degenerate_input() -> None:
    x = np.array([0.0, 1.0, 3.0, 4.0])
    adjusted = control_variate_estimate(2 * x + 1, x, 10.0)
    assert adjusted is not None
    assert adjusted.mean == pytest.approx(21.0) and adjusted.ci95 == pytest.approx(0.0, abs=1e-9)
    assert adjusted.beta == pytest.approx(2.0) and adjusted.control_mean == 2.0
    assert control_variate_estimate(np.ones(5), np.full(5, 3.0), 3.0) is None
    assert control_variate_estimate(np.ones(2), np.arange(2.0), 0.5) is None
    with pytest.raises(ValueError, match="3 returns but 2 controls"):
        control_variate_estimate(np.ones(3), np.ones(2), 1.0)
