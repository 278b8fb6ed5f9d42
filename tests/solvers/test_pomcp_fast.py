"""The compiled POMCP backend against the pure-Python reference.

Both backends draw a 32-bit seed per decision from the planner's generator and consume the same
MT19937 uniforms in the same order, so for a fixed seed and a simulation budget they must build
the same tree: same action, same visit counts per root action, same Q-values (to rounding).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from sapomdp.assembly import run_config
from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.belief_filter import initial_goal_belief
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.planners import make_policy
from sapomdp.config import load
from sapomdp.core.belief import CategoricalBelief
from sapomdp.errors import UserError
from sapomdp.problems.tiger import LISTEN, OPEN_RIGHT, Tiger
from sapomdp.solvers.compiled_model import compile_model
from sapomdp.solvers.pomcp import (
    FastPOMCPPlanner,
    POMCPSolver,
    RandomStream,
    RolloutPolicy,
    SearchBackend,
)
from sapomdp.solvers.pomcp_numba import ArrayTree
from sapomdp.solvers.random_stream import UniformStream


def _sa_model_and_belief(*overrides: str) -> tuple[SharedAutonomyPOMDP, GoalBelief]:
    config = load(None, overrides)
    model = SharedAutonomyPOMDP.from_config(config)
    belief = GoalBelief.from_prior(
        np.asarray(config.scene.ee_start),
        initial_goal_belief(config),
        config.object_names,
        model.environment.goals,
        config.belief.inconsistency_prior,
        model.silence,
    )
    return model, belief


def _both(model: Any, **kwargs: Any) -> tuple[Any, Any]:
    python = POMCPSolver(backend=SearchBackend.PYTHON, **kwargs).solve(model)
    numba = POMCPSolver(backend=SearchBackend.NUMBA, **kwargs).solve(model)
    return python, numba


def _assert_same_decision(a: tuple[int, dict[str, Any]], b: tuple[int, dict[str, Any]]) -> None:
    (act_a, info_a), (act_b, info_b) = a, b
    assert act_a == act_b
    assert info_a["visits"] == info_b["visits"]
    assert info_a["simulations"] == info_b["simulations"]
    assert info_a["tree_nodes"] == info_b["tree_nodes"]
    np.testing.assert_allclose(info_a["q_values"], info_b["q_values"], rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("rollout", [RolloutPolicy.MODEL, RolloutPolicy.RANDOM])
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_backends_agree_on_the_shared_autonomy_pomdp(rollout: RolloutPolicy, seed: int) -> None:
    model, belief = _sa_model_and_belief()
    python, numba = _both(
        model, max_simulations=200, exploration_constant=5.0, rollout=rollout, seed=seed
    )
    moved = GoalBelief(
        belief.ee + np.array([0.05, 0.1, -0.08]), belief.log_joint, belief.names, belief.positions
    )
    for b in (belief, moved, belief):  # consecutive decisions keep drawing the same seeds
        _assert_same_decision(python.action_info(b), numba.action_info(b))


@pytest.mark.parametrize("silence", ["reactive", "adaptive"])
@pytest.mark.parametrize("delay", ["0", "0.2"])
@pytest.mark.parametrize("rollout", [RolloutPolicy.MODEL, RolloutPolicy.RANDOM])
@pytest.mark.parametrize("seed", [0, 3])
def test_backends_agree_under_reactive_silence(
    rollout: RolloutPolicy, seed: int, delay: str, silence: str
) -> None:
    """The history in the state (H = delay + 1 positions) and the press probability from the
    motion seen: the compiled step must draw exactly as the Python one. Adaptive: the root
    draws the operator's kind with the goal (``hidden_probs``, 2N entries) and each kind
    presses its own way."""
    model, belief = _sa_model_and_belief(
        f'belief.silence="{silence}"', f"belief.silence_delay={delay}"
    )
    assert len(belief.hidden_probs) == (6 if silence == "adaptive" else 3)
    assert belief.history is not None
    assert model.compiled_model().state_size == 3 * (1 + len(belief.history))
    python, numba = _both(
        model, max_simulations=200, exploration_constant=5.0, rollout=rollout, seed=seed
    )
    goal = model.environment.goals[2]
    # the robot was seen heading toward the lemon, then away from it, then at it
    toward = belief.ee + 0.01 * (goal - belief.ee) / np.linalg.norm(goal - belief.ee)
    histories = [
        np.array([belief.ee, *[toward] * (len(belief.history) - 1)]),
        np.array([toward, *[belief.ee] * (len(belief.history) - 1)]),
        np.array([goal] * len(belief.history)),
    ]
    for history, ee in zip(histories, (toward, belief.ee, goal), strict=True):
        b = GoalBelief(ee, belief.log_joint, belief.names, belief.positions, history)
        _assert_same_decision(python.action_info(b), numba.action_info(b))


@pytest.mark.parametrize("seed", [0, 5, 11])
def test_backends_agree_on_tiger(seed: int) -> None:
    python, numba = _both(
        Tiger(),
        max_simulations=400,
        max_depth=20,
        exploration_constant=20.0,
        rollout=RolloutPolicy.RANDOM,
        seed=seed,
    )
    for probs in ([0.5, 0.5], [0.9, 0.1], [0.02, 0.98]):
        belief = CategoricalBelief.from_probs(probs)
        _assert_same_decision(python.action_info(belief), numba.action_info(belief))


@pytest.mark.parametrize("robot_grasp", ["vetoable", "final"])
@pytest.mark.parametrize("offset", [0.03, 0.005])
def test_backends_agree_near_a_goal_where_rollouts_terminate(
    robot_grasp: str, offset: float
) -> None:
    """Near an object and within reach of it (offset 5 mm), where the robot's grasp is tried
    at the root and a key pressed with it cancels it or not (``model.robot_grasp``)."""
    model, belief = _sa_model_and_belief(f'model.robot_grasp="{robot_grasp}"')
    near = GoalBelief(
        model.environment.goals[2] + np.array([offset, 0.0, 0.0]),
        belief.log_joint,
        belief.names,
        belief.positions,
    )
    python, numba = _both(model, max_simulations=300, exploration_constant=5.0, seed=4)
    _assert_same_decision(python.action_info(near), numba.action_info(near))


def test_fast_planner_listens_at_uniform_belief_and_opens_when_sure() -> None:
    solver = POMCPSolver(
        max_simulations=20_000,
        max_depth=20,
        exploration_constant=100.0,
        rollout=RolloutPolicy.RANDOM,
        seed=1,
        backend=SearchBackend.NUMBA,
    )
    planner = solver.solve(Tiger())
    assert isinstance(planner, FastPOMCPPlanner)
    action, info = planner.action_info(CategoricalBelief.uniform(2))
    assert action == LISTEN
    assert info["simulations"] == 20_000 and sum(info["visits"]) == 20_000
    assert info["tree_nodes"] > 1
    sure_left = CategoricalBelief.from_probs([0.999, 0.001])
    assert planner.action(sure_left) == OPEN_RIGHT


def test_fast_planner_is_deterministic_for_a_seed() -> None:
    model, belief = _sa_model_and_belief()

    def run() -> list[tuple[int, list[int], list[float]]]:
        planner = POMCPSolver(max_simulations=3000, seed=9, backend=SearchBackend.NUMBA).solve(
            model
        )
        out = []
        for _ in range(3):
            action, info = planner.action_info(belief)
            out.append((action, info["visits"], info["q_values"]))
        return out

    assert run() == run()


def test_time_budget_stops_the_fast_search() -> None:
    planner = POMCPSolver(
        max_simulations=10**9,
        max_time_s=0.02,
        max_depth=20,
        rollout=RolloutPolicy.RANDOM,
        backend=SearchBackend.NUMBA,
    ).solve(Tiger())
    _, info = planner.action_info(CategoricalBelief.uniform(2))
    assert 0 < info["simulations"] < 10**9
    assert sum(info["visits"]) == info["simulations"]


def test_array_tree_grows_and_keeps_its_contents() -> None:
    tree = ArrayTree(3, 2, capacity=4)
    tree.action_visits[2, 1] = 7
    tree.children[3, 2, 1] = 2
    tree.size = 4
    tree.reserve(10)
    assert tree.capacity >= 10
    assert tree.action_visits[2, 1] == 7 and tree.children[3, 2, 1] == 2
    assert (tree.children[4:] == -1).all() and (tree.node_visits[4:] == 0).all()
    tree.clear()
    assert tree.size == 1 and tree.action_visits.sum() == 0 and (tree.children == -1).all()


def test_uniform_stream_draws_like_a_seeded_mt19937() -> None:
    stream = UniformStream(12345)
    reference = np.random.RandomState(12345).random_sample(2000)
    draws = [stream.random() for _ in range(2000)]
    assert draws == reference.tolist()
    assert UniformStream(1).integers(6) == int(np.random.RandomState(1).random_sample() * 6)
    p = np.array([0.2, 0.5, 0.3])
    u = np.random.RandomState(2).random_sample()
    assert UniformStream(2).choice(3, p=p) == int(np.searchsorted(np.cumsum(p), u, "right"))


def test_invalid_configurations_are_rejected() -> None:
    with pytest.raises(ValueError, match="per-decision"):
        POMCPSolver(backend=SearchBackend.NUMBA, random_stream=RandomStream.GENERATOR)
    with pytest.raises(ValueError, match="rollout"):
        POMCPSolver(backend=SearchBackend.NUMBA, rollout=RolloutPolicy.MODEL).solve(Tiger())

    class Opaque:
        pass

    with pytest.raises(TypeError, match="python POMCP backend"):
        compile_model(Opaque())
    with pytest.raises(UserError, match=r"planner\.backend"):
        load(overrides=["planner.backend=cuda"])


def test_make_policy_uses_the_compiled_backend_by_default() -> None:
    config = load()
    model = SharedAutonomyPOMDP.from_config(config)
    policy, _ = make_policy(config, model, seed=0)
    assert isinstance(policy, FastPOMCPPlanner)
    python_config = load(overrides=["planner.backend=python"])
    python_policy, _ = make_policy(python_config, model, seed=0)
    assert not isinstance(python_policy, FastPOMCPPlanner)


@pytest.mark.parametrize(
    "extra", [(), ('belief.silence="adaptive"', 'operator.kind="reactive"')], ids=["", "adaptive"]
)
def test_episodes_are_identical_on_both_backends(extra: tuple[str, ...]) -> None:
    common = ["planner.budget_simulations=150", "episode.max_steps=8", *extra]
    numba = run_config(load(overrides=[*common, "planner.backend=numba"]))
    python = run_config(load(overrides=[*common, "planner.backend=python"]))
    assert [r.to_json() for r in numba.records] == [r.to_json() for r in python.records]


@pytest.mark.parametrize("robot_grasp", ["vetoable", "final"])
@pytest.mark.parametrize("offset", [0.03, 0.005])
def test_exact_root_grasp_value_on_both_backends(robot_grasp: str, offset: float) -> None:
    """``exact_root_values``: the search is the one without it (same visits, same sampled
    values), and the decision takes the grasp's exact ``b(o)·R − (1 − b(o))·P`` only where the
    model has one — with a final grasp and an object within reach (offset 5 mm), not 3 cm away
    and not with a vetoable grasp."""
    model, belief = _sa_model_and_belief(f'model.robot_grasp="{robot_grasp}"')
    near = GoalBelief(
        model.environment.goals[2] + np.array([offset, 0.0, 0.0]),
        belief.log_joint,
        belief.names,
        belief.positions,
    )
    plain = POMCPSolver(backend=SearchBackend.NUMBA, max_simulations=300, exploration_constant=5.0)
    _, sampled = plain.solve(model).action_info(near)
    python, numba = _both(
        model, max_simulations=300, exploration_constant=5.0, exact_root_values=True
    )
    decision = python.action_info(near)
    _assert_same_decision(decision, numba.action_info(near))
    action, info = decision
    assert info["visits"] == sampled["visits"]
    np.testing.assert_allclose(info["sampled_q_values"], sampled["q_values"], rtol=1e-12)
    exact = info["q_values"][model.grasp]
    if robot_grasp == "final" and offset < model.goal_threshold:
        b = float(near.probs[2])
        rewards = model.rewards
        assert exact == pytest.approx(
            rewards.goal_reward * b - rewards.wrong_goal_penalty * (1.0 - b)
        )
        assert (rewards.goal_reward, rewards.wrong_goal_penalty) == (10.0, 20.0)  # the defaults
        assert exact != pytest.approx(sampled["q_values"][model.grasp])
    else:
        assert exact == sampled["q_values"][model.grasp]
    tried = np.asarray(info["visits"]) > 0
    tried[model.grasp] |= np.isfinite(model.exact_root_values(near)[model.grasp])
    assert action == int(np.argmax(np.where(tried, info["q_values"], -np.inf)))


def test_exact_root_grasp_value_is_the_config_setting() -> None:
    """``planner.grasp_value = "exact"`` builds a POMCP planner that decides with the model's
    exact root values (the default); ``"sampled"`` decides with the search's own means."""
    for value, expected in (("sampled", False), ("exact", True)):
        config = load(None, [f'planner.grasp_value="{value}"'])
        model = SharedAutonomyPOMDP.from_config(config)
        policy, _ = make_policy(config, model, 0)
        assert isinstance(policy, FastPOMCPPlanner)
        assert (policy.root_values is not None) is expected
    assert load(None, []).planner.grasp_value.value == "exact"
