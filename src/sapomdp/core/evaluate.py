"""Monte Carlo policy evaluation: mean discounted return with a Student-t 95 % confidence
interval over independently seeded runs.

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

    @property
    def interval(self) -> tuple[float, float]:
        return self.mean - self.ci95, self.mean + self.ci95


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
    returns = np.array(
        [
            recorder.simulate(
                model, policy, updater, initial_belief, np.random.default_rng([seed, i])
            ).discounted_return
            for i in range(runs)
        ]
    )
    mean, half, sd = student_t_interval(returns)
    return EvaluationResult(mean, half, sd, runs, seed, max_steps, tuple(float(r) for r in returns))
