"""Compiled POMCP on dense and sparse tabular models against the pure-Python reference.

As for Tiger and the SAPOMDP (tests/solvers/test_pomcp_fast.py): both backends draw a 32-bit seed
per decision and consume the same MT19937 uniforms, so for a seed and a simulation budget they
build the same tree — on the dense Tiger table, on Tag and RockSample(7, 8) (sparse), from the
generator classes and from the shipped ``.pomdp`` files, with random and MDP-greedy rollouts.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sapomdp.core.belief import CategoricalBelief
from sapomdp.core.sparse import SparseTabularPOMDP
from sapomdp.core.tabular import TabularPOMDP
from sapomdp.problems.cassandra import read_pomdp
from sapomdp.problems.rocksample import EAST, rocksample
from sapomdp.problems.tag import tag
from sapomdp.problems.tiger import Tiger
from sapomdp.solvers.compiled_model import compile_model
from sapomdp.solvers.mdp_rollout import MDPRolloutModel
from sapomdp.solvers.pomcp import FastPOMCPPlanner, POMCPSolver, RolloutPolicy, SearchBackend
from sapomdp.solvers.tabular_compiled import row_cumsums, tabular_compiled_model

PROBLEMS = Path(__file__).parents[2] / "examples" / "problems"


def _assert_same_trees(model: Any, beliefs: list[CategoricalBelief], **kwargs: Any) -> None:
    python = POMCPSolver(backend=SearchBackend.PYTHON, **kwargs).solve(model)
    numba = POMCPSolver(backend=SearchBackend.NUMBA, **kwargs).solve(model)
    assert isinstance(numba, FastPOMCPPlanner)
    for belief in beliefs:  # consecutive decisions keep drawing the same seeds
        (act_p, info_p), (act_n, info_n) = python.action_info(belief), numba.action_info(belief)
        assert act_p == act_n
        assert info_p["visits"] == info_n["visits"]
        assert (info_p["simulations"], info_p["tree_nodes"]) == (
            info_n["simulations"],
            info_n["tree_nodes"],
        )
        np.testing.assert_allclose(info_p["q_values"], info_n["q_values"], rtol=1e-12, atol=1e-9)


def _rocksample_beliefs(model: Any) -> list[CategoricalBelief]:
    start = model.initial_belief()
    moved = model.updater().update(start, EAST, 0)
    return [start, moved]


@pytest.mark.parametrize("rollout", [RolloutPolicy.RANDOM, RolloutPolicy.MODEL])
@pytest.mark.parametrize("seed", [0, 7])
def test_same_tree_on_the_dense_tiger_table(rollout: RolloutPolicy, seed: int) -> None:
    model = MDPRolloutModel.from_model(Tiger().to_tabular())
    beliefs = [CategoricalBelief.from_probs(p) for p in ([0.5, 0.5], [0.85, 0.15])]
    _assert_same_trees(
        model, beliefs, max_simulations=300, max_depth=20, exploration_constant=20.0,
        rollout=rollout, seed=seed,
    )  # fmt: skip


@pytest.mark.parametrize("rollout", [RolloutPolicy.RANDOM, RolloutPolicy.MODEL])
def test_same_tree_on_tag(rollout: RolloutPolicy) -> None:
    model = tag()
    start = model.initial_belief()
    near = CategoricalBelief.from_probs(np.eye(model.n_states)[3 * 30 + 4] + 1e-3 * model.initial)
    _assert_same_trees(
        MDPRolloutModel.from_model(model), [start, near], max_simulations=300, max_depth=30,
        exploration_constant=10.0, rollout=rollout, seed=2,
    )  # fmt: skip


@pytest.mark.parametrize("seed", [0, 5])
def test_same_tree_on_rocksamples_own_compiled_step(seed: int) -> None:
    """RockSample's compiled step (computed from the state's bits, not its tables) against its
    own Python step, random rollouts, from the start and after moves and checks."""
    model = rocksample(7, 8)
    assert compile_model(model).name.startswith("rocksample")
    beliefs = _rocksample_beliefs(model)
    beliefs.append(model.updater().update(beliefs[-1], 5 + 3, 1))  # rock 3 read "good"
    _assert_same_trees(
        model, beliefs, max_simulations=400, max_depth=90, horizon_epsilon=0.0,
        exploration_constant=20.0, rollout=RolloutPolicy.RANDOM, seed=seed,
    )  # fmt: skip


@pytest.mark.parametrize("rollout", [RolloutPolicy.RANDOM, RolloutPolicy.MODEL])
def test_same_tree_on_the_rocksample_generator(rollout: RolloutPolicy) -> None:
    model = rocksample(7, 8)
    _assert_same_trees(
        MDPRolloutModel.from_model(model), _rocksample_beliefs(model), max_simulations=300,
        max_depth=40, exploration_constant=20.0, rollout=rollout, seed=5,
    )  # fmt: skip


@pytest.mark.parametrize("name", ["tag.pomdp", "rocksample_7_8.pomdp"])
def test_same_tree_on_the_shipped_files(name: str) -> None:
    model = read_pomdp(PROBLEMS / name)
    assert isinstance(model, SparseTabularPOMDP)
    _assert_same_trees(
        MDPRolloutModel.from_model(model), [model.initial_belief()], max_simulations=200,
        max_depth=30, exploration_constant=20.0, rollout=RolloutPolicy.MODEL, seed=1,
    )  # fmt: skip


def test_terminal_root_samples_are_skipped_like_the_reference() -> None:
    model = rocksample(4, 2)
    probs = np.zeros(model.n_states)
    probs[model.terminal_state] = 0.5
    probs[model.encode(3, 1, [True, False])] = 0.5  # one step from the exit
    belief = CategoricalBelief.from_probs(probs)
    _assert_same_trees(
        model.to_sparse(), [belief], max_simulations=200, max_depth=10, rollout=RolloutPolicy.RANDOM
    )
    planner = POMCPSolver(
        backend=SearchBackend.NUMBA, max_simulations=200, rollout=RolloutPolicy.RANDOM
    ).solve(model)
    _, info = planner.action_info(belief)
    assert info["simulations"] == 200 and 0 < sum(info["visits"]) < 200


def test_compile_model_takes_every_tabular_form() -> None:
    tiger = Tiger().to_tabular()
    assert compile_model(tiger).n_actions == 3
    sparse = SparseTabularPOMDP.from_dense(tiger)
    compiled = compile_model(sparse)
    assert not compiled.has_rollout_policy and compiled.state_size == 0
    assert compile_model(rocksample(4, 2)).n_observations == 3
    assert compile_model(MDPRolloutModel.from_model(tag())).has_rollout_policy
    with pytest.raises(ValueError, match="rollout_actions"):
        tabular_compiled_model(tiger, [0, 5])


def test_fast_planner_finds_the_obvious_moves() -> None:
    model = rocksample(7, 8)
    on_good_rock = model.encode(2, 0, [True] + [False] * 7)  # rock 0 at (2, 0)
    belief = CategoricalBelief.from_probs(np.eye(model.n_states)[on_good_rock])
    planner = POMCPSolver(
        backend=SearchBackend.NUMBA, max_simulations=5000, max_depth=30, exploration_constant=20.0,
    ).solve(MDPRolloutModel.from_model(model))  # fmt: skip
    assert model.action_names()[planner.action(belief)] == "sample"


@settings(max_examples=25, deadline=None)
@given(st.lists(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=6), min_size=1, max_size=8))
def test_row_cumsums_equal_numpy_cumsum_per_row(rows: list[list[float]]) -> None:
    values = np.concatenate([np.asarray(r) for r in rows])
    indptr = np.concatenate([[0], np.cumsum([len(r) for r in rows])]).astype(np.int64)
    got = row_cumsums(indptr, values)
    want = np.concatenate([np.cumsum(r) for r in rows])
    assert got.tolist() == want.tolist()  # bit for bit


def test_same_tree_on_a_dense_model_with_uniform_rows() -> None:
    t = np.repeat(np.array([[[1 / 3, 1 / 3, 1 / 3]]]), 3, axis=1)
    model = TabularPOMDP.from_arrays(t, np.ones((1, 3, 1)), np.zeros((1, 3)), 0.9)
    _assert_same_trees(
        model, [model.initial_belief()], max_simulations=300, max_depth=8,
        rollout=RolloutPolicy.RANDOM,
    )  # fmt: skip
