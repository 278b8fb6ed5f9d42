from __future__ import annotations

import math

import numpy as np

from sapomdp.autonomy.config import SAConfig
from sapomdp.benchmarks.speed.simulation_rates import median_rate, sa_rates, sa_setup, tiger_rates
from sapomdp.solvers.pomcp import POMCPSolver
from tests.benchmarks.speed.conftest import TINY

PLANNERS = ("numba", "python", "pomdp_py")


def test_tiger_rates_are_positive_for_every_planner() -> None:
    rates = tiger_rates(TINY)
    assert set(rates) == set(PLANNERS)
    assert all(math.isfinite(r) and r > 0 for r in rates.values())


def test_sapomdp_rates_depth_and_a_timed_decision(paper: SAConfig) -> None:
    rates = sa_rates(TINY, paper)
    assert set(rates) == {*PLANNERS, "sims_per_decision_100ms", "depth"}
    assert all(rates[p] > 0 for p in PLANNERS)
    model, _ = sa_setup(paper)
    depth = POMCPSolver(max_depth=paper.planner.max_depth).effective_depth(model.discount)
    assert rates["depth"] == depth > 0
    assert rates["sims_per_decision_100ms"] >= 1


def test_sa_setup_starts_at_the_prior(paper: SAConfig) -> None:
    model, belief = sa_setup(paper)
    np.testing.assert_allclose(belief.ee, paper.scene.ee_start)
    assert len(model.environment.goals) == len(paper.object_names)
    assert set(belief.as_dict()) == set(paper.object_names)
    assert math.isclose(sum(belief.as_dict().values()), 1.0)


def test_median_rate_times_each_decision_after_a_warm_up() -> None:
    calls: list[int] = []

    def plan() -> int:
        calls.append(1)
        return 1000

    assert median_rate(plan, repeats=3) > 0
    assert len(calls) == 4  # one untimed warm-up, three timed decisions
    assert median_rate(plan, repeats=2, warm_up=False) > 0
    assert len(calls) == 6
