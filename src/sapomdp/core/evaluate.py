"""Monte Carlo policy evaluation: mean discounted return with a Student-t 95 % confidence
interval over independently seeded runs, and optionally a control-variate estimate.

Run ``i`` of ``evaluate(..., seed=s)`` uses ``numpy.random.default_rng([s, i])``, so any single run
can be replayed and results do not depend on how runs are split across workers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypeVar

import numpy as np
from scipy.special import stdtrit

from sapomdp.core.policy import Policy
from sapomdp.core.pomdp import GenerativePOMDP
from sapomdp.core.simulate import HistoryRecorder, Updater

StateT = TypeVar("StateT")
BeliefT = TypeVar("BeliefT")


@dataclass(frozen=True)
class EvaluationResult:
    """Discounted returns of ``runs`` episodes (model reward units).

    ``ci95`` is the half-width of the two-sided 95 % Student-t interval for the mean
    (``t_{0.975, n−1} · sd / √n``); with one run it is infinite.
    """

    mean: float
    ci95: float
    std: float
    runs: int
    seed: int
    max_steps: int
    returns: tuple[float, ...]
    initial_states: tuple[object, ...]

    @property
    def interval(self) -> tuple[float, float]:
        return self.mean - self.ci95, self.mean + self.ci95


@dataclass(frozen=True)
class ControlVariateEstimate:
    """The mean return corrected by a control ``X`` of known mean (Glasserman 2004, §4.1):
    ``mean(Y) − β̂ (mean(X) − E[X])`` with ``β̂`` the least-squares slope of the returns on the
    controls, and a 95 % Student-t half-width from the regression residuals (``n − 2``
    degrees of freedom; as in Glasserman's large-sample interval, the slope's own error term
    ``(mean(X) − E[X])² / Σ(X − mean(X))²`` is left out — ≈ 1.5 % of the width on RockSample's
    20 runs). With the start state's MDP value as ``X``, most of the spread that comes from
    which start states were drawn (e.g. how many rocks are good) is removed.

    Attributes:
        mean: corrected mean return, reward units.
        ci95: half-width of its 95 % interval.
        beta: the fitted slope β̂.
        control_mean: ``mean(X)`` over the runs' start states.
        control_expectation: ``E[X]`` under the start belief.
    """

    mean: float
    ci95: float
    beta: float
    control_mean: float
    control_expectation: float

    @property
    def interval(self) -> tuple[float, float]:
        return self.mean - self.ci95, self.mean + self.ci95


def control_variate_estimate(
    returns: np.ndarray, controls: np.ndarray, expectation: float
) -> ControlVariateEstimate | None:
    """:class:`ControlVariateEstimate` of ``returns`` with ``controls`` (same length, known mean
    ``expectation``); ``None`` with fewer than 3 runs or a constant control."""
    y, x = np.asarray(returns, np.float64), np.asarray(controls, np.float64)
    if y.shape != x.shape:
        raise ValueError(f"{y.size} returns but {x.size} controls")
    n = y.size
    dx = x - x.mean()
    sxx = float(dx @ dx)
    if n < 3 or not sxx > 1e-12 * max(1.0, float(np.abs(x).max()) ** 2):
        return None
    beta = float(dx @ (y - y.mean())) / sxx
    residuals = y - y.mean() - beta * dx
    sd = float(np.sqrt(residuals @ residuals / (n - 2)))
    mean = float(y.mean() - beta * (x.mean() - expectation))
    half = float(stdtrit(n - 2, 0.975) * sd / np.sqrt(n))
    return ControlVariateEstimate(mean, half, beta, float(x.mean()), float(expectation))


def student_t_interval(values: np.ndarray) -> tuple[float, float, float]:
    """``(mean, half-width of the 95 % t interval, sample standard deviation)``."""
    n = values.size
    if n == 0:
        raise ValueError("no values to summarise")
    mean = float(values.mean())
    if n == 1:
        return mean, float("inf"), 0.0
    sd = float(values.std(ddof=1))
    return mean, float(stdtrit(n - 1, 0.975) * sd / np.sqrt(n)), sd


def evaluate(
    model: GenerativePOMDP[StateT],
    policy: Policy[BeliefT],
    updater: Updater[BeliefT],
    initial_belief: BeliefT,
    runs: int,
    seed: int,
    max_steps: int,
) -> EvaluationResult:
    """Mean discounted return of ``policy`` over ``runs`` episodes of at most ``max_steps`` steps,
    each starting from a state drawn from ``initial_belief``."""
    if runs < 1:
        raise ValueError(f"runs must be at least 1, got {runs}")
    recorder = HistoryRecorder(max_steps)
    histories = [
        recorder.simulate(model, policy, updater, initial_belief, np.random.default_rng([seed, i]))
        for i in range(runs)
    ]
    returns = np.array([h.discounted_return for h in histories])
    mean, half, sd = student_t_interval(returns)
    return EvaluationResult(
        mean, half, sd, runs, seed, max_steps, tuple(float(r) for r in returns),
        tuple(h.initial_state for h in histories),
    )  # fmt: skip
