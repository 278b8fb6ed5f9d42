"""Point-based solvers on sparse models: the same backups, successors and bounds as dense."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from tests.conftest import models

from sapomdp.core.sparse import SparseTabularPOMDP
from sapomdp.core.tabular import TabularPOMDP
from sapomdp.problems.rocksample import rocksample
from sapomdp.solvers import bounds, sparse_bounds
from sapomdp.solvers.hsvi import HSVISolver
from sapomdp.solvers.pbvi import PBVISolver
from sapomdp.solvers.qmdp import QMDPSolver


@settings(max_examples=30, deadline=None)
@given(models)
def test_sparse_primitives_match_the_dense_ones(model: TabularPOMDP) -> None:
    sparse = SparseTabularPOMDP.from_dense(model)
    rng = np.random.default_rng(0)
    beliefs = rng.dirichlet(np.ones(model.n_states), size=4)
    alphas = rng.normal(size=(3, model.n_states))
    for dense_out, sparse_out in zip(
        bounds.successors(model, beliefs), sparse_bounds.successors(sparse, beliefs), strict=True
    ):
        np.testing.assert_allclose(sparse_out, dense_out, atol=1e-12)
    _, _, val, _ = bounds.backup(model, alphas, beliefs)
    s_vec, s_act, s_val, s_choice = sparse_bounds.backup(sparse, alphas, beliefs)
    for vec, act, choice in zip(s_vec, s_act, s_choice, strict=True):  # the plan it encodes
        future = (model.O[act].T * alphas[choice]).sum(axis=0)
        np.testing.assert_allclose(vec, model.R[act] + model.discount * model.T[act] @ future)
    np.testing.assert_allclose(s_val, val, atol=1e-9)
    np.testing.assert_allclose((s_vec * beliefs).sum(axis=1), s_val, atol=1e-9)
    if model.discount < 1:
        np.testing.assert_allclose(
            sparse_bounds.blind_lower_bound(sparse), bounds.blind_lower_bound(model), atol=1e-8
        )
        q = bounds.mdp_q_values(model, 1e-9, 10_000)
        np.testing.assert_allclose(
            sparse_bounds.fast_informed_bound(sparse, q, float("inf")),
            bounds.fast_informed_bound(model, q, float("inf")),
            atol=1e-8,
        )


@settings(max_examples=15, deadline=None)
@given(models)
def test_solvers_give_the_same_bounds_on_both_forms(model: TabularPOMDP) -> None:
    sparse = SparseTabularPOMDP.from_dense(model)
    # Iteration budgets only: a time cap would stop the two forms at different iterations on a
    # loaded machine. The forms sum in different orders, so compare relatively.
    pbvi = PBVISolver(max_time_s=600, max_iterations=15)
    hsvi = HSVISolver(max_time_s=600, max_trials=15)
    for solver in (pbvi, hsvi):
        dense_stats = solver.solve(model).stats
        sparse_stats = solver.solve(sparse).stats
        assert dense_stats is not None and sparse_stats is not None
        assert dense_stats.lower is not None and dense_stats.upper is not None
        assert sparse_stats.lower is not None and sparse_stats.upper is not None
        assert sparse_stats.lower <= sparse_stats.upper + 1e-9
        assert dense_stats.lower <= dense_stats.upper + 1e-9
        assert sparse_stats.lower == pytest.approx(dense_stats.lower, rel=1e-6, abs=1e-6)
        if solver is hsvi:
            assert sparse_stats.upper == pytest.approx(dense_stats.upper, rel=1e-6, abs=1e-6)
        # PBVI refines its upper bound only while that has taken less time than the lower
        # bound's backups, so its upper bound depends on each form's speed: valid (checked
        # above) but not equal between the forms
    q_dense = QMDPSolver().solve(model, model.initial).stats
    q_sparse = QMDPSolver().solve(sparse, sparse.initial).stats
    assert q_dense is not None and q_sparse is not None
    assert abs(q_dense.upper - q_sparse.upper) < 1e-9  # type: ignore[operator]


def test_hsvi_brackets_the_dense_value_on_a_sparse_rocksample() -> None:
    rs = rocksample(4, 4)
    dense, sparse = rs.to_tabular(), rs.to_sparse()
    assert sparse.allclose(dense)
    stats = HSVISolver(max_time_s=3).solve(sparse).stats
    ref = HSVISolver(max_time_s=3).solve(dense).stats
    assert stats is not None and ref is not None
    assert stats.lower is not None and stats.upper is not None
    assert ref.lower is not None and ref.upper is not None
    assert stats.lower <= ref.upper + 1e-6 and ref.lower <= stats.upper + 1e-6
