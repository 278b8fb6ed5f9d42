"""One-step lookahead execution: never below the solver's lower bound."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from tests.conftest import models

from sapomdp.core.evaluate import evaluate
from sapomdp.core.tabular import DiscreteUpdater, TabularPOMDP
from sapomdp.problems.tiger import Tiger
from sapomdp.solvers.hsvi import HSVISolver
from sapomdp.solvers.lookahead import LookaheadPolicy, lookahead_q
from sapomdp.solvers.pbvi import PBVISolver


@settings(max_examples=25, deadline=None)
@given(models)
def test_alpha_sets_are_uniformly_improvable(model: TabularPOMDP) -> None:
    """``max_a Q_L(b, a) ≥ L(b)`` at random beliefs: the condition under which lookahead on the
    vectors scores at least the reported lower bound."""
    if model.discount >= 1:
        return
    beliefs = np.random.default_rng(0).dirichlet(np.ones(model.n_states), size=50)
    beliefs = np.vstack([beliefs, np.eye(model.n_states), model.initial[None]])
    for solver in (PBVISolver(max_time_s=600, max_iterations=20), HSVISolver(max_trials=20)):
        policy = solver.solve(model)
        lower = (beliefs @ policy.alphas.T).max(axis=1)
        improved = lookahead_q(model, policy.alphas, beliefs).max(axis=1)
        assert (improved >= lower - 1e-9).all()


def test_lookahead_scores_at_least_the_lower_bound_on_tiger() -> None:
    model = Tiger().to_tabular()
    policy = PBVISolver(max_time_s=600).solve(model)  # to its gap: a budget only ends a hang
    assert policy.stats is not None and policy.stats.lower is not None
    result = evaluate(
        model,
        LookaheadPolicy(model, policy),
        DiscreteUpdater(model),
        model.initial_belief(),
        300,
        0,
        100,
    )
    assert result.mean + result.ci95 >= policy.stats.lower
