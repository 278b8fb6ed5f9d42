from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.conftest import models

from sapomdp.core.belief import BeliefError, CategoricalBelief
from sapomdp.core.pomdp import GenerativePOMDP
from sapomdp.core.sparse import SparseTabularPOMDP, SparseUpdater
from sapomdp.core.tabular import DiscreteUpdater, TabularModelError, TabularPOMDP


def _tables(n_s: int = 2, n_a: int = 2, n_o: int = 2) -> tuple[list[np.ndarray], ...]:
    T = [np.full((n_s, n_s), 1.0 / n_s) for _ in range(n_a)]
    O = [np.full((n_s, n_o), 1.0 / n_o) for _ in range(n_a)]
    return T, O


def test_bad_transition_row_is_named_like_the_dense_model() -> None:
    T, O = _tables()
    T[1][0] = [0.5, 0.4]
    with pytest.raises(TabularModelError, match=r"T row \(a=go, s=left\) sums to 0.9") as info:
        SparseTabularPOMDP.from_matrices(
            T, O, np.zeros((2, 2)), 0.9, state_labels=["left", "right"], action_labels=["s", "go"]
        )
    assert (info.value.table, info.value.index) == ("T", (1, 0))


def test_negative_nan_and_shape_errors() -> None:
    T, O = _tables()
    O[0][1] = [1.2, -0.2]
    with pytest.raises(TabularModelError, match=r"O row \(a=0, s'=1\) has a negative"):
        SparseTabularPOMDP.from_matrices(T, O, np.zeros((2, 2)), 0.9)
    T, O = _tables()
    T[0][0, 0] = np.nan
    with pytest.raises(TabularModelError, match=r"T row \(a=0, s=0\) has a negative or non-finite"):
        SparseTabularPOMDP.from_matrices(T, O, np.zeros((2, 2)), 0.9)
    T, O = _tables()
    with pytest.raises(TabularModelError, match=r"T\[1\] must have shape \(2, 2\)"):
        SparseTabularPOMDP.from_matrices([T[0], np.eye(3)], O, np.zeros((2, 2)), 0.9)
    with pytest.raises(TabularModelError, match=r"R must be a finite \(2, 2\) array"):
        SparseTabularPOMDP.from_matrices(T, O, np.full((2, 2), np.inf), 0.9)
    with pytest.raises(TabularModelError, match="discount"):
        SparseTabularPOMDP.from_matrices(T, O, np.zeros((2, 2)), 1.5)
    with pytest.raises(TabularModelError, match=r"start distribution sums to 0\.5"):
        SparseTabularPOMDP.from_matrices(T, O, np.zeros((2, 2)), 0.9, [0.25, 0.25])


def test_terminal_states_must_be_absorbing_with_zero_reward() -> None:
    T, O = _tables()
    with pytest.raises(TabularModelError, match="terminal state 1 must be absorbing"):
        SparseTabularPOMDP.from_matrices(T, O, np.zeros((2, 2)), 0.9, terminal=[False, True])
    T = [np.array([[0.5, 0.5], [0.0, 1.0]])] * 2
    model = SparseTabularPOMDP.from_matrices(T, O, np.zeros((2, 2)), 0.9, terminal=[0, 1])
    assert model.is_terminal(1) and not model.is_terminal(0)


def test_a_model_can_be_built_from_another_models_read_only_matrices() -> None:
    T, O = _tables()
    first = SparseTabularPOMDP.from_matrices(T, O, np.ones((2, 2)), 0.9)
    second = SparseTabularPOMDP.from_matrices(first.T, first.O, first.R, 0.8, terminal=None)
    assert second.discount == 0.8
    assert all((a != b).nnz == 0 for a, b in zip(first.T, second.T, strict=True))
    assert second.T[0] is not first.T[0]


@settings(max_examples=30, deadline=None)
@given(models)
def test_sparse_round_trip_and_updates_match_the_dense_model(model: TabularPOMDP) -> None:
    sparse = SparseTabularPOMDP.from_dense(model)
    assert sparse.allclose(model) and sparse.to_dense().allclose(model)
    assert np.allclose(
        sparse.expected_next(np.arange(model.n_states)),
        model.expected_next(np.arange(model.n_states, dtype=float)),
    )
    dense_up, sparse_up = DiscreteUpdater(model), SparseUpdater(sparse)
    belief = model.initial_belief()
    rng = np.random.default_rng(0)
    state = belief.sample(rng)
    for _ in range(4):
        action = int(rng.integers(model.n_actions))
        step = sparse.step(state, action, rng)
        assert (
            model.T[action, state, step.next_state] > 0
            and model.O[action, step.next_state, step.observation] > 0
        )
        expected = dense_up.update(belief, action, step.observation)
        got = sparse_up.update(belief, action, step.observation)
        assert np.allclose(got.probs, expected.probs, atol=1e-12)
        belief, state = expected, step.next_state


def test_sampling_follows_the_rows() -> None:
    T = [sp.csr_matrix(np.array([[0.0, 0.25, 0.75], [1, 0, 0], [0, 0, 1]]))]
    O = [sp.csr_matrix(np.array([[1.0, 0], [0, 1], [0.5, 0.5]]))]
    model = SparseTabularPOMDP.from_matrices(T, O, np.zeros((1, 3)), 0.9, [1, 0, 0])
    assert isinstance(model, GenerativePOMDP)
    rng = np.random.default_rng(1)
    nxt = [model.step(0, 0, rng).next_state for _ in range(4000)]
    assert set(nxt) == {1, 2}
    assert abs(np.mean(np.array(nxt) == 2) - 0.75) < 0.03
    assert model.nnz == 4 + 4 and model.nbytes > 0


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**31))
def test_impossible_observation_raises(seed: int) -> None:
    T = [np.eye(2)]
    O = [np.array([[1.0, 0.0], [1.0, 0.0]])]
    model = SparseTabularPOMDP.from_matrices(T, O, np.zeros((1, 2)), 0.9)
    with pytest.raises(BeliefError):
        SparseUpdater(model).update(CategoricalBelief.uniform(2), 0, 1)


def test_to_dense_refuses_huge_models() -> None:
    n = 5000
    eye = sp.identity(n, format="csr")
    model = SparseTabularPOMDP.from_matrices(
        [eye], [sp.csr_matrix(np.ones((n, 1)))], np.zeros((1, n)), 0.9
    )
    with pytest.raises(ValueError, match="dense entries"):
        model.to_dense()
