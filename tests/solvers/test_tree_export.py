"""Tree export against the searches' own counts: POMCP (both backends, one tree) and DESPOT."""

from __future__ import annotations

import copy
import json
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sapomdp.core.belief import CategoricalBelief
from sapomdp.problems.tiger import Tiger
from sapomdp.solvers.despot import DESPOTSolver
from sapomdp.solvers.pomcp import POMCPSolver, RolloutPolicy, SearchBackend
from sapomdp.solvers.tree_export import (
    ExportLimits,
    TreeFormat,
    despot_tree_json,
    pomcp_particle_beliefs,
    pomcp_tree_json,
    render_tree,
)


def _belief_nodes(node: dict[str, Any]) -> Iterator[dict[str, Any]]:
    yield node
    for action in node.get("children", []):
        for child in action["children"]:
            yield from _belief_nodes(child)


def _tiger_planner(backend: SearchBackend, seed: int, sims: int) -> Any:
    solver = POMCPSolver(
        max_simulations=sims, backend=backend, seed=seed, rollout=RolloutPolicy.RANDOM,
        exploration_constant=50.0,
    )  # fmt: skip
    return solver.solve(Tiger())


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), sims=st.integers(1, 400), p=st.floats(0.05, 0.95))
def test_pomcp_export_matches_the_search_counts(seed: int, sims: int, p: float) -> None:
    planner = _tiger_planner(SearchBackend.NUMBA, seed, sims)
    belief = CategoricalBelief.from_probs(np.array([p, 1 - p]))
    _, info = planner.action_info(belief)
    view = planner.last_tree()
    tiger = Tiger()
    tree = pomcp_tree_json(
        view, tiger.action_names(), tiger.observation_names(),
        limits=ExportLimits(max_depth=50, min_visits=0), simulations=info["simulations"],
    )  # fmt: skip
    root = tree["root"]
    assert root["visits"] == info["simulations"] == sims  # no terminal root states in Tiger
    assert [a["visits"] for a in root["children"]] == [v for v in info["visits"] if v > 0]
    for a in root["children"]:
        assert a["q"] == pytest.approx(info["q_values"][tiger.action_names().index(a["action"])])
    seen = 0
    for node in _belief_nodes(root):
        seen += 1
        assert node["visits"] == int(view.node_visits[node["id"]])
        if node["children"]:
            assert sum(a["visits"] for a in node["children"]) == node["visits"]
        for action in node["children"]:
            lo, hi = action["q_interval"]
            assert lo <= action["q"] <= hi
            assert sum(c["visits"] for c in action["children"]) <= action["visits"]
    # every node with a visit is exported when nothing is limited
    assert seen == int(np.count_nonzero(view.node_visits)) + (view.node_visits[0] == 0)


def test_both_backends_build_the_same_tree_and_the_particles_count_the_visits() -> None:
    belief = CategoricalBelief.from_probs(np.array([0.3, 0.7]))
    fast = _tiger_planner(SearchBackend.NUMBA, 7, 500)
    rng_before = copy.deepcopy(fast.rng)
    fast.action_info(belief)
    own = fast.last_tree()
    view, beliefs = pomcp_particle_beliefs(
        fast.solver, Tiger(), rng_before, belief, int, ["tiger-left", "tiger-right"]
    )
    np.testing.assert_array_equal(view.node_visits, own.node_visits)
    np.testing.assert_array_equal(view.action_visits, own.action_visits)
    np.testing.assert_array_equal(view.edges, own.edges)
    np.testing.assert_allclose(view.action_values, own.action_values, rtol=1e-12)
    assert set(beliefs) == {int(n) for n in np.flatnonzero(own.node_visits)}
    for dist in beliefs.values():
        assert sum(dist.values()) == pytest.approx(1.0)
    # the root's particles are samples of the root belief: all 500 of them
    assert beliefs[0]["tiger-right"] == pytest.approx(0.7, abs=0.1)
    # listening says where the tiger is (85 %): after "hear left" the left side dominates
    listen = Tiger().action_names().index("listen")
    hear_left = Tiger().observation_names().index("tiger-left")
    child = next(int(c) for n, a, o, c in own.edges if n == 0 and a == listen and o == hear_left)
    assert beliefs[child]["tiger-left"] > beliefs[0]["tiger-left"]


def test_the_views_are_read_only_copies() -> None:
    planner = _tiger_planner(SearchBackend.NUMBA, 1, 50)
    with pytest.raises(RuntimeError, match="no decision"):
        planner.last_tree()
    planner.action_info(CategoricalBelief.from_probs(np.array([0.5, 0.5])))
    view = planner.last_tree()
    with pytest.raises(ValueError, match="read-only"):
        view.node_visits[0] = 0
    planner.action_info(CategoricalBelief.from_probs(np.array([0.9, 0.1])))
    assert view.node_visits[0] == 50  # the next search did not change the copy


def test_limits_cut_depth_and_visits() -> None:
    planner = _tiger_planner(SearchBackend.NUMBA, 3, 300)
    planner.action_info(CategoricalBelief.from_probs(np.array([0.5, 0.5])))
    tiger = Tiger()
    names = (tiger.action_names(), tiger.observation_names())
    shallow = pomcp_tree_json(planner.last_tree(), *names, limits=ExportLimits(max_depth=0))
    for action in shallow["root"]["children"]:
        assert action["children"] == []
    busy = pomcp_tree_json(planner.last_tree(), *names, limits=ExportLimits(5, min_visits=40))
    for node in _belief_nodes(busy["root"]):
        assert node["id"] == 0 or node["visits"] >= 40
        assert all(a["visits"] >= 40 for a in node["children"])
    assert max(n["depth"] for n in _levels(busy["root"])) <= 5
    deep = pomcp_tree_json(planner.last_tree(), *names, limits=ExportLimits(2, min_visits=0))
    assert max(n["depth"] for n in _levels(deep["root"])) == 2
    assert max(n["depth"] for n in _levels(shallow["root"])) == 0


def _levels(node: dict[str, Any], depth: int = 0) -> Iterator[dict[str, Any]]:
    for action in node.get("children", []):
        for child in action["children"]:
            yield from _levels(child, depth + 1)
    yield {"depth": depth}


def test_despot_export_matches_its_scenarios() -> None:
    model = Tiger().to_tabular()
    planner = DESPOTSolver(scenarios=64, max_time_s=None, max_trials=40, seed=5).solve(model)
    with pytest.raises(RuntimeError, match="no decision"):
        planner.last_tree()  # the warm-up's tree is not handed out
    _, info = planner.action_info(model.initial_belief())
    view = planner.last_tree()
    with pytest.raises(ValueError, match="read-only"):
        view.node["count"][0] = 0
    tree = despot_tree_json(view, model, limits=ExportLimits(max_depth=4))
    root = tree["root"]
    assert root["scenarios"] == 64
    assert tree["nodes"] == info["tree_nodes"]
    for a, action in enumerate(root["children"]):
        assert action["q_interval"] == pytest.approx([info["q_lower"][a], info["q_upper"][a]])
    for node in _belief_nodes(root):
        for action in node["children"]:
            lo, hi = action["q_interval"]
            assert lo <= hi + 1e-9
            if action["children"] and not action["omitted_children"]:
                # every scenario goes to exactly one observation's child
                assert sum(c["scenarios"] for c in action["children"]) == node["scenarios"]
                assert len({c["observation"] for c in action["children"]}) == len(
                    action["children"]
                )
        assert sum(node["belief"].values()) == pytest.approx(1.0)
    # after hearing the tiger on the left, more of the scenarios have it there
    listen = next(a for a in root["children"] if a["action"] == "listen")
    left = next(c for c in listen["children"] if c["observation"] == "tiger-left")
    assert left["belief"].get("tiger-left", 0) > root["belief"].get("tiger-left", 0)


def test_json_and_dot_render() -> None:
    planner = _tiger_planner(SearchBackend.NUMBA, 2, 100)
    planner.action_info(CategoricalBelief.from_probs(np.array([0.5, 0.5])))
    tiger = Tiger()
    tree = pomcp_tree_json(
        planner.last_tree(), tiger.action_names(), tiger.observation_names(),
        limits=ExportLimits(max_depth=1),
    )  # fmt: skip
    assert json.loads(render_tree(tree, TreeFormat.JSON)) == tree
    dot = render_tree(tree, TreeFormat.DOT)
    assert dot.startswith("digraph pomcp_tree {") and dot.rstrip().endswith("}")
    ids = {line.split()[0] for line in dot.splitlines() if "[shape=" in line}
    edges = [line.split() for line in dot.splitlines() if "->" in line]
    assert edges and all(e[0] in ids and e[2].rstrip(";") in ids for e in edges)
    assert dot.count("shape=ellipse") == sum(1 for _ in _belief_nodes(tree["root"]))
