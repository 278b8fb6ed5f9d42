from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest
from hypothesis import given, settings
from tests.conftest import models

from sapomdp.core.evaluate import evaluate
from sapomdp.core.tabular import DiscreteUpdater, TabularPOMDP
from sapomdp.problems.rocksample import rocksample
from sapomdp.problems.tiger import Tiger
from sapomdp.solvers import pbvi as pbvi_module
from sapomdp.solvers.alpha import AlphaVectorPolicy
from sapomdp.solvers.bounds import UnsupportedModelError
from sapomdp.solvers.hsvi import HSVISolver
from sapomdp.solvers.pbvi import PBVISolver
from sapomdp.solvers.planning_clock import PlanningClock

TIGER_VALUE = 19.37  # SARSOP: 19.3711 ≤ V* ≤ 19.3721

#: A time budget that only ends a hang: these tests stop the solvers by their gap, iteration or
#: trial limits, so that what they check is the same on a loaded machine (the budget itself is
#: tested below with a budget of 0, which stops at the first check whatever the machine).
CEILING_S = 600.0


def _monotone(policy: AlphaVectorPolicy) -> None:
    assert policy.stats is not None
    lowers = [p.lower for p in policy.stats.trace]
    uppers = [p.upper for p in policy.stats.trace]
    assert all(b >= a - 1e-9 for a, b in pairwise(lowers))
    assert all(b <= a + 1e-9 for a, b in pairwise(uppers))  # type: ignore[operator]
    assert lowers[-1] > lowers[0] and uppers[-1] < uppers[0]  # type: ignore[operator]


@pytest.mark.parametrize(
    "solver", [PBVISolver(max_time_s=CEILING_S), HSVISolver(max_time_s=CEILING_S)]
)
def test_tiger_value_and_bounds(solver: PBVISolver | HSVISolver) -> None:
    model = Tiger().to_tabular()
    policy = solver.solve(model)
    stats = policy.stats
    assert stats is not None and stats.upper is not None and stats.lower is not None
    assert abs(policy.value(model.initial_belief()) - TIGER_VALUE) < 0.01
    assert stats.lower <= 19.3721 + 1e-6 and stats.upper >= 19.3711 - 1e-6
    assert stats.gap is not None and stats.gap <= solver.target_gap + 1e-9  # stopped by its gap
    limit = solver.max_iterations if isinstance(solver, PBVISolver) else solver.max_trials
    assert stats.iterations < limit
    _monotone(policy)
    assert policy.action([0.5, 0.5]) == 0  # listen at the uniform belief
    assert policy.action([0.02, 0.98]) == 1  # open the left door when the tiger is right


@pytest.mark.parametrize("expansion", ["ssea", "ssra", "ger"])
def test_every_expansion_strategy_gives_valid_bounds(expansion: str) -> None:
    model = Tiger().to_tabular()
    policy = PBVISolver(max_iterations=60, expansion=expansion, seed=3).solve(model)  # type: ignore[arg-type]
    stats = policy.stats
    assert stats is not None and stats.lower is not None and stats.upper is not None
    assert stats.lower <= 19.3721 and stats.upper >= 19.3711
    assert stats.iterations == 60


@settings(max_examples=15, deadline=None)
@given(models)
def test_pbvi_and_hsvi_bounds_bracket_each_other(model: TabularPOMDP) -> None:
    pbvi = PBVISolver(max_time_s=CEILING_S, max_iterations=80).solve(model).stats
    hsvi = HSVISolver(max_time_s=CEILING_S, max_trials=200).solve(model).stats
    assert pbvi is not None and hsvi is not None
    assert pbvi.lower is not None and pbvi.upper is not None
    assert hsvi.lower is not None and hsvi.upper is not None
    tol = 1e-7 * (1 + abs(hsvi.upper))
    assert pbvi.lower <= pbvi.upper + tol and hsvi.lower <= hsvi.upper + tol
    assert pbvi.lower <= hsvi.upper + tol and hsvi.lower <= pbvi.upper + tol


def test_small_rocksample_is_solved_within_its_bounds() -> None:
    model = rocksample(3, 2).to_tabular()
    pbvi = PBVISolver(max_time_s=CEILING_S, max_iterations=80).solve(model)
    reference = HSVISolver(max_time_s=CEILING_S).solve(model).stats  # to its gap: 40 trials
    assert pbvi.stats is not None and reference is not None
    assert reference.gap is not None and reference.gap < 1e-2
    assert pbvi.stats.lower is not None and pbvi.stats.upper is not None
    assert reference.lower is not None and reference.upper is not None
    assert pbvi.stats.lower <= reference.upper + 1e-9
    assert pbvi.stats.upper >= reference.lower - 1e-9
    assert reference.upper - pbvi.stats.lower < 1.0
    returns = evaluate(model, pbvi, DiscreteUpdater(model), model.initial_belief(), 200, 0, 60)
    assert returns.interval[1] >= pbvi.stats.lower - 0.1  # the policy achieves its lower bound


def test_a_zero_time_budget_stops_at_the_first_check() -> None:
    """``max_time_s`` is honoured: with no time at all PBVI stops after its first sweep and
    HSVI before its first trial (on either clock), with the valid, loose bounds they have."""
    model = Tiger().to_tabular()
    solved = [PBVISolver(max_time_s=0).solve(model).stats]
    solved += [HSVISolver(max_time_s=0, clock=clock).solve(model).stats for clock in PlanningClock]
    assert [s.iterations for s in solved if s is not None] == [1, 0, 0]
    for stats in solved:
        assert stats is not None and stats.lower is not None and stats.upper is not None
        assert stats.lower <= 19.3711 and stats.upper >= 19.3721 and stats.upper - stats.lower > 1


def test_pbvi_splits_work_not_time_between_its_bounds(monkeypatch: pytest.MonkeyPatch) -> None:
    """Where PBVI stops does not depend on how fast the machine is: the same solve with a clock
    whose every reading is a second later than the last (a very slow machine)
    gives the same vectors and bounds, as long as the budget itself does not bind."""
    model = Tiger().to_tabular()
    solver = PBVISolver(max_time_s=1e9, max_iterations=120)
    calm = solver.solve(model)
    readings = iter(range(10**9))
    monkeypatch.setattr(pbvi_module.time, "perf_counter", lambda: float(next(readings)))
    loaded = solver.solve(model)
    assert calm.stats is not None and loaded.stats is not None
    assert (calm.stats.iterations, calm.stats.lower, calm.stats.upper) == (
        loaded.stats.iterations,
        loaded.stats.lower,
        loaded.stats.upper,
    )
    assert np.array_equal(calm.alphas, loaded.alphas)


def test_pbvi_policy_achieves_its_lower_bound_on_tiger() -> None:
    model = Tiger().to_tabular()
    policy = PBVISolver(max_time_s=CEILING_S).solve(model)
    result = evaluate(model, policy, DiscreteUpdater(model), model.initial_belief(), 200, 1, 100)
    assert result.interval[0] <= TIGER_VALUE <= result.interval[1]


def test_undiscounted_models_are_refused() -> None:
    model = TabularPOMDP.from_arrays(np.ones((1, 1, 1)), np.ones((1, 1, 1)), [[1.0]], 1.0)
    with pytest.raises(UnsupportedModelError, match="discount below 1"):
        PBVISolver().solve(model)
    with pytest.raises(UnsupportedModelError):
        HSVISolver().solve(model)


def test_hsvi_on_a_cpu_clock_is_the_same_search() -> None:
    """The clock only decides when to stop: with a trial limit and time to spare, the same
    bounds on either clock."""
    model = Tiger().to_tabular()
    runs = [
        HSVISolver(max_time_s=600, max_trials=15, clock=clock).solve(model).stats
        for clock in PlanningClock
    ]
    assert runs[0] is not None and runs[1] is not None
    assert (runs[0].lower, runs[0].upper) == (runs[1].lower, runs[1].upper)
    assert runs[0].iterations == runs[1].iterations == 15
