from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.conftest import models

from sapomdp.core.tabular import TabularPOMDP
from sapomdp.solvers.bounds import SawtoothUpperBound, backup, successors


def _naive_backup(model: TabularPOMDP, alphas: np.ndarray, b: np.ndarray) -> tuple[float, int]:
    best = (-np.inf, -1)
    for a in range(model.n_actions):
        total = float(b @ model.R[a])
        for o in range(model.n_observations):
            g = [model.discount * b @ model.T[a] @ (model.O[a, :, o] * alpha) for alpha in alphas]
            total += max(g)
        best = max(best, (total, -a))
    return best[0], -best[1]


@settings(max_examples=40, deadline=None)
@given(models, st.integers(0, 2**32 - 1))
def test_backup_matches_the_definition(model: TabularPOMDP, seed: int) -> None:
    rng = np.random.default_rng(seed)
    alphas = rng.normal(size=(3, model.n_states))
    beliefs = rng.dirichlet(np.ones(model.n_states), size=4)
    vecs, acts, vals, choices = backup(model, alphas, beliefs)
    for b, vec, act, val, choice in zip(beliefs, vecs, acts, vals, choices, strict=True):
        future = (model.O[act].T * alphas[choice]).sum(axis=0)  # the plan the vector encodes
        np.testing.assert_allclose(vec, model.R[act] + model.discount * model.T[act] @ future)
        expected, _ = _naive_backup(model, alphas, b)
        assert abs(val - expected) < 1e-9
        assert abs(vec @ b - val) < 1e-9  # the vector attains the backed-up value at b
        assert 0 <= act < model.n_actions


@settings(max_examples=40, deadline=None)
@given(models, st.integers(0, 2**32 - 1))
def test_successors_are_bayes_updates(model: TabularPOMDP, seed: int) -> None:
    b = np.random.default_rng(seed).dirichlet(np.ones(model.n_states))
    p_obs, nxt = successors(model, b[None])
    for a in range(model.n_actions):
        for o in range(model.n_observations):
            joint = (b @ model.T[a]) * model.O[a, :, o]
            assert abs(p_obs[0, a, o] - joint.sum()) < 1e-12
            if joint.sum() > 0:
                np.testing.assert_allclose(nxt[0, a, o], joint / joint.sum(), atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 6), st.integers(0, 2**32 - 1))
def test_sparse_sawtooth_matches_the_dense_formula(n_s: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    corners = rng.uniform(5, 10, n_s)
    bound = SawtoothUpperBound(corners)
    points = rng.dirichlet(np.full(n_s, 0.5), size=5)
    points[points < 0.05] = 0.0
    points /= points.sum(axis=1, keepdims=True)
    for p in points:
        bound.add(p, float(p @ corners) - rng.uniform(0, 3))
    queries = rng.dirichlet(np.ones(n_s), size=7)
    expected = []
    for q in queries:
        vals = [q @ corners]
        for p, u in zip(points[: bound.n_points], bound.values, strict=False):
            support = p > 0
            vals.append(q @ corners + (u - p @ corners) * np.min(q[support] / p[support]))
        expected.append(min(vals))
    kept = bound.value(queries)
    assert np.all(kept <= queries @ corners + 1e-12)
    for p in points:  # every added point's bound holds at the point itself
        assert bound.value(p[None])[0] <= p @ corners + 1e-12
    if bound.n_points == len(points):
        np.testing.assert_allclose(kept, expected, atol=1e-9)
