"""Pruned alpha-vector sets keep every vector their kept vectors continue with."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.conftest import models

from sapomdp.core.tabular import TabularPOMDP
from sapomdp.solvers.bounds import backup, blind_lower_bound
from sapomdp.solvers.vector_set import VectorSet


def _plan_value(model: TabularPOMDP, v: VectorSet, k: int) -> np.ndarray:
    act, kids = v.actions[k], v.children[k]
    future = (model.O[act].T * v.alphas[kids]).sum(axis=0)
    return np.asarray(model.R[act] + model.discount * model.T[act] @ future)


@settings(max_examples=25, deadline=None)
@given(models, st.integers(0, 2**32 - 1))
def test_pruning_keeps_the_continuations_of_kept_vectors(model: TabularPOMDP, seed: int) -> None:
    if model.discount >= 1:
        return
    rng = np.random.default_rng(seed)
    vectors = VectorSet.blind(model, blind_lower_bound(model))
    for _ in range(4):
        beliefs = rng.dirichlet(np.ones(model.n_states), size=5)
        vec, act, _, choice = backup(model, vectors.alphas, beliefs)
        vectors = vectors.with_backups(vec, act, choice, first=bool(rng.integers(2)))
        vectors = vectors.pruned(beliefs[:2])
        assert (vectors.children >= 0).all() and (vectors.children < vectors.size).all()
        for k in range(vectors.size):  # every vector is still the plan it was built as
            np.testing.assert_allclose(vectors.alphas[k], _plan_value(model, vectors, k), atol=1e-8)


def test_the_vectors_best_at_the_points_survive() -> None:
    alphas = np.array([[1.0, 0.0], [0.0, 1.0], [0.6, 0.6], [0.2, 0.2]])
    v = VectorSet(alphas, np.zeros(4, np.int64), np.array([[0], [1], [3], [3]]))
    kept = v.pruned(np.array([[1.0, 0.0], [0.5, 0.5]]))
    # 0 is best at the corner, 2 at the middle; 2 continues with 3, which is kept with it
    assert kept.alphas.tolist() == [[1.0, 0.0], [0.6, 0.6], [0.2, 0.2]]
    assert kept.children.tolist() == [[0], [2], [2]]
