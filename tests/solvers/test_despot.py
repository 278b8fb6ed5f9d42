"""The compiled DESPOT planner on tabular models."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pytest

from sapomdp.core.belief import CategoricalBelief
from sapomdp.core.policy import NoDecision
from sapomdp.core.sparse import SparseTabularPOMDP
from sapomdp.problems.rocksample import rocksample
from sapomdp.problems.tag import tag
from sapomdp.problems.tiger import LISTEN, OPEN_RIGHT, Tiger
from sapomdp.solvers import despot_numba
from sapomdp.solvers.bounds import mdp_q_values
from sapomdp.solvers.despot import DefaultPolicy, DESPOTSolver
from sapomdp.solvers.planning_clock import PlanningClock
from sapomdp.solvers.tabular_compiled import determinized_step, tabular_data


def test_tiger_listens_when_unsure_and_opens_when_sure() -> None:
    planner = DESPOTSolver(scenarios=200, max_depth=20, max_time_s=None, max_trials=300).solve(
        Tiger().to_tabular()
    )
    action, info = planner.action_info(CategoricalBelief.uniform(2))
    assert action == LISTEN
    assert info["lower"] <= info["upper"] + 1e-9 and info["trials"] > 0
    assert planner.action(CategoricalBelief.from_probs([0.99, 0.01])) == OPEN_RIGHT


def test_bounds_bracket_and_tighten_with_trials() -> None:
    model = rocksample(4, 2)
    belief = model.initial_belief()
    gaps = []
    for trials in (1, 50):
        planner = DESPOTSolver(scenarios=100, max_time_s=None, max_trials=trials).solve(model)
        _, info = planner.action_info(belief)
        assert info["lower"] <= info["upper"] + 1e-9
        assert np.all(np.asarray(info["q_lower"]) <= np.asarray(info["q_upper"]) + 1e-9)
        gaps.append(info["upper"] - info["lower"])
    assert gaps[1] < gaps[0]


def test_samples_a_rock_known_to_be_good() -> None:
    model = rocksample(7, 8)
    state = model.encode(2, 0, [True] + [False] * 7)  # on rock 0, which is good
    belief = CategoricalBelief.from_probs(np.eye(model.n_states)[state])
    planner = DESPOTSolver(scenarios=50, max_time_s=None, max_trials=100).solve(model)
    assert model.action_names()[planner.action(belief)] == "sample"


def test_same_seed_same_decisions_and_sparse_form_accepted() -> None:
    model = SparseTabularPOMDP.from_dense(Tiger().to_tabular())

    def run() -> list[int]:
        planner = DESPOTSolver(scenarios=64, max_time_s=None, max_trials=40, seed=3).solve(model)
        return [planner.action(CategoricalBelief.from_probs([p, 1 - p])) for p in (0.5, 0.7, 0.97)]

    assert run() == run()


def test_invalid_settings_and_beliefs_are_refused() -> None:
    with pytest.raises(ValueError, match="scenarios"):
        DESPOTSolver(scenarios=0)
    with pytest.raises(ValueError, match="xi"):
        DESPOTSolver(xi=0.0)
    with pytest.raises(TypeError, match="tabular"):
        DESPOTSolver().solve(object())
    model = rocksample(4, 2)
    planner = DESPOTSolver(scenarios=10, max_time_s=None, max_trials=5).solve(model)
    with pytest.raises(NoDecision, match="terminal"):
        planner.action(CategoricalBelief.from_probs(np.eye(model.n_states)[-1]))


def test_tree_pools_grow_and_stop_at_the_memory_cap() -> None:
    model = rocksample(7, 8)
    belief = model.initial_belief()
    grown = DESPOTSolver(scenarios=500, max_time_s=None, max_trials=400, seed=1).solve(model)
    start_mb = grown._tree.nbytes() / 1e6
    _, info = grown.action_info(belief)
    assert info["trials"] == 400 and not info["tree_full"]
    assert info["tree_mb"] > start_mb  # the 400 trials needed more than the first pools
    assert info["lower"] <= info["upper"] + 1e-9
    capped = DESPOTSolver(
        scenarios=500, max_time_s=None, max_trials=400, seed=1, max_tree_mb=start_mb + 1
    ).solve(model)
    action, info = capped.action_info(belief)
    assert info["tree_full"] and info["trials"] < 400
    assert info["tree_mb"] <= start_mb + 1
    assert 0 <= action < model.n_actions and info["lower"] <= info["upper"] + 1e-9


def test_max_tree_mb_is_validated() -> None:
    with pytest.raises(ValueError, match="max_tree_mb"):
        DESPOTSolver(max_tree_mb=0.5)


def test_an_absorbing_state_not_marked_terminal_is_decided_without_search() -> None:
    # A .pomdp file cannot mark RockSample's exit terminal: there the bounds agree to within
    # value iteration's error, so no time is spent searching.
    rs = rocksample(4, 2).to_sparse()
    unmarked = SparseTabularPOMDP.from_matrices(rs.T, rs.O, rs.R, rs.discount, rs.initial)
    planner = DESPOTSolver(scenarios=100, max_time_s=5.0).solve(unmarked)
    _, info = planner.action_info(CategoricalBelief.from_probs(np.eye(rs.n_states)[-1]))
    assert info["trials"] == 0
    assert abs(info["upper"] - info["lower"]) < 1e-4


def _mode_policy_return(model: Any, states: list[int], streams: Any, policy: Any) -> float:
    """The MODE-MDP default policy's summed return on ``states`` (scenario k = position k),
    written out in Python with the compiled model's determinized step."""
    data = tabular_data(model)
    states, total, disc = list(states), 0.0, 1.0
    for d in range(streams.shape[1]):
        live = [s for s in states if not model.terminal[s]]
        if not live:
            break
        counts: dict[int, int] = {}
        mode, best = -1, 0
        for s in live:  # the first state to reach the top count, in particle order
            counts[s] = counts.get(s, 0) + 1
            if counts[s] > best:
                mode, best = s, counts[s]
        a = int(policy[mode])
        steps = [
            determinized_step(data.ints, data.floats, s, a, streams[k, d, 0], streams[k, d, 1])
            for k, s in enumerate(states)
        ]
        states = [int(s2) for s2, _, _ in steps]
        total += disc * sum(r for _, _, r in steps)
        disc *= model.discount
    return total


def test_mode_mdp_default_policy_is_the_python_loop_and_raises_the_root_lower_bound() -> None:
    model = tag()
    rng = np.random.default_rng(4)
    k, depth = 40, 30
    states = rng.choice(np.flatnonzero(model.initial), size=k)
    streams = rng.random((k, depth, 2))
    policy = np.argmax(mdp_q_values(model, 1e-6, 10_000), axis=0)
    data = tabular_data(model)
    particles = np.asarray(states, np.int32)
    value = despot_numba._policy_value(
        data.ints, data.floats, model.discount, streams, policy, 0, k, 0,
        np.arange(k, dtype=np.int32), particles, np.zeros(k, np.int64),
        np.zeros(model.n_states, np.int64),
    )  # fmt: skip
    assert value == pytest.approx(_mode_policy_return(model, list(states), streams, policy))
    roots = {}
    for default in DefaultPolicy:
        planner = DESPOTSolver(
            scenarios=k, max_depth=depth, max_time_s=None, max_trials=1, default_policy=default
        ).solve(model)
        _, info = planner.action_info(CategoricalBelief.from_probs(model.initial))
        assert info["lower"] <= info["upper"] + 1e-9
        roots[default] = info
    # Tag's blind policies never tag a moving opponent reliably: the mode policy's bound is higher
    assert roots[DefaultPolicy.MODE_MDP]["lower"] > roots[DefaultPolicy.BLIND]["lower"]


def test_a_cpu_clock_budget_counts_process_time() -> None:
    assert PlanningClock.CPU.reader() is time.process_time
    assert PlanningClock.WALL.reader() is time.perf_counter
    planner = DESPOTSolver(scenarios=100, max_time_s=0.05, clock=PlanningClock.CPU).solve(tag())
    _, info = planner.action_info(CategoricalBelief.from_probs(tag().initial))
    assert info["trials"] > 0 and info["lower"] <= info["upper"] + 1e-9
