from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.model import SAState, SharedAutonomyPOMDP
from sapomdp.config import SAConfig, SceneObject, Space, load
from sapomdp.core.belief import CategoricalBelief
from sapomdp.core.pomdp import GenerativePOMDP


def test_from_objects_maps_objects_to_the_paper_tuple() -> None:
    objects = [SceneObject("a", (0.5, 0.0, 0.8)), SceneObject("b", (0.6, 0.2, 0.8))]
    m = SharedAutonomyPOMDP.from_objects(objects)
    assert isinstance(m, GenerativePOMDP)
    assert m.n_goals == 2 and m.discount == 0.7 and m.dt == 0.1
    np.testing.assert_allclose(m.environment.workspace_low, [0, -1, 0])
    np.testing.assert_allclose(m.environment.workspace_high, [2, 1, 2])
    assert m.environment.obstacles == ()
    np.testing.assert_allclose(m.environment.goals[0], [0.5, 0.0, 0.85])


@pytest.mark.parametrize("space", [Space.TWO_D, Space.THREE_D])
def test_action_and_observation_spaces(space: Space) -> None:
    m = SharedAutonomyPOMDP.from_config(load(None, [f'scene.space="{space.value}"']))
    n = 5 if space is Space.TWO_D else 7  # stay/none and the directions
    assert m.n_actions == n + 1 and m.n_observations == n + 1  # and the grasp
    assert m.action_names()[0] == "stay" and m.observation_names()[0] == "none"
    assert m.action_names()[m.grasp] == "grasp" == m.observation_names()[m.grasp]
    if space is Space.TWO_D:
        assert np.all(m.environment.goals[:, 2] == SAConfig().scene.ee_start[2])


def test_step_moves_clips_and_rewards_progress() -> None:
    m = SharedAutonomyPOMDP.from_config(SAConfig().replace())
    rng = np.random.default_rng(0)
    goal = 0
    start = np.array(SAConfig().scene.ee_start)
    a = m.greedy_action(start, goal)
    step = m.step(SAState(start, goal), a, rng)
    moved = np.linalg.norm(step.next_state.ee - start)
    assert 0 < moved <= m.step_size + 1e-12
    d0 = np.linalg.norm(m.environment.goals[goal] - start)
    d1 = np.linalg.norm(m.environment.goals[goal] - step.next_state.ee)
    assert step.reward == pytest.approx(50.0 * (d0 - d1) - 0.1)
    corner = m.step(SAState(np.array([2.0, 1.0, 2.0]), 0), 1, rng).next_state.ee
    assert np.all(corner <= [2.0, 1.0, 2.0])


def test_reaching_a_goal_point_ends_nothing() -> None:
    m = SharedAutonomyPOMDP.from_config(SAConfig())
    rng = np.random.default_rng(0)
    goal = m.environment.goals[0]
    for g in range(m.n_goals):
        for a in range(m.grasp):  # every motion, from on the goal point
            step = m.step(SAState(goal.copy(), g), a, rng)
            assert not step.terminal or step.observation == m.grasp  # only a grasp ends it
    assert not m.is_terminal(SAState(goal.copy(), 0))


def test_grasp_pays_the_goal_reward_on_the_goal_and_the_penalty_on_another() -> None:
    m = SharedAutonomyPOMDP.from_config(SAConfig().replace())
    m.input_probability = 0.0  # a silent operator: the robot's grasp decides
    rng = np.random.default_rng(0)
    near = m.environment.goals[0] + [0.011, 0.0, 0.0]
    win = m.step(SAState(near, 0), m.grasp, rng)
    assert win.terminal and win.reward == m.rewards.goal_reward
    loss = m.step(SAState(near, 1), m.grasp, rng)
    assert loss.terminal and loss.reward == -m.rewards.wrong_goal_penalty
    far = np.array(SAConfig().scene.ee_start)
    stay = m.step(SAState(far, 0), m.grasp, rng)  # out of reach: a stay
    assert not stay.terminal and np.array_equal(stay.next_state.ee, far)
    assert stay.reward == pytest.approx(-m.rewards.step_cost)


@pytest.mark.parametrize("robot_grasp", ["vetoable", "final"])
def test_a_key_cancels_the_models_robot_grasp_only_when_vetoable(robot_grasp: str) -> None:
    """At the bowl with the operator wanting the lemon and always pressing: a key cancels the
    robot's wrong grasp in the vetoable model (a move follows) and not in the final one
    (the penalty); the loop's own rule (``grasp_outcome``) is the vetoable one either way."""
    m = SharedAutonomyPOMDP.from_config(load(None, [f'model.robot_grasp="{robot_grasp}"']))
    m.input_probability = 1.0
    rng = np.random.default_rng(0)
    at_bowl = m.environment.goals[0].copy()
    step = m.step(SAState(at_bowl, 2), m.grasp, rng)
    assert step.observation not in (0, m.grasp)  # a key toward the lemon
    if robot_grasp == "final":
        assert step.terminal and step.reward == -m.rewards.wrong_goal_penalty
    else:
        assert not step.terminal and not np.array_equal(step.next_state.ee, at_bowl)
    assert m.grasp_outcome(at_bowl, m.grasp, step.observation) is None
    assert m.planned_grasp_outcome(at_bowl, m.grasp, 0) == 0 == m.grasp_outcome(at_bowl, m.grasp, 0)


def test_the_planners_operator_requests_the_grasp_at_its_goal() -> None:
    m = SharedAutonomyPOMDP.from_config(SAConfig())
    m.input_probability = 1.0
    rng = np.random.default_rng(0)
    at_bowl = m.environment.goals[0].copy()
    step = m.step(SAState(at_bowl, 0), 0, rng)
    assert step.observation == m.grasp and step.terminal
    assert step.reward == m.rewards.goal_reward
    elsewhere = m.step(SAState(at_bowl, 2), 0, rng)  # goal lemon: a key, not a grasp
    assert elsewhere.observation not in (0, m.grasp) and not elsewhere.terminal


def test_goal_q_values_prefer_heading_to_the_goal() -> None:
    m = SharedAutonomyPOMDP.from_config(SAConfig())
    ee = np.array(SAConfig().scene.ee_start)
    q = m.goal_q_values(ee)
    assert q.shape == (m.n_goals, m.n_actions)
    for g in range(m.n_goals):
        assert int(np.argmax(q[g])) == m.greedy_action(ee, g)
    at_bowl = m.environment.goals[0].copy()
    q = m.goal_q_values(at_bowl)
    assert int(np.argmax(q[0])) == m.grasp  # known goal, within reach: grasp
    assert q[1, m.grasp] == -m.rewards.wrong_goal_penalty


def test_exact_root_values_know_only_a_final_grasp_within_reach() -> None:
    """The robot's grasp within reach of object o under ``robot_grasp = "final"`` ends the
    episode with R or −P whatever the operator does: ``b(o)·R − (1 − b(o))·P``, the mean of
    the model's own step over goals drawn from b. Everything else is unknown (NaN)."""
    config = load(None, [])
    model = SharedAutonomyPOMDP.from_config(config)
    probs = np.array([0.2, 0.1, 0.7])
    belief = GoalBelief.from_prior(
        model.environment.goals[2].copy(),
        CategoricalBelief.from_probs(probs),
        config.object_names,
        model.environment.goals,
        0.0,
        None,
    )
    values = model.exact_root_values(belief)
    assert np.isnan(values[: model.grasp]).all()
    assert values[model.grasp] == pytest.approx(0.7 * 10.0 - 0.3 * 20.0)  # R = 10, P = 20
    rng = np.random.default_rng(0)
    returns = [
        model.step(SAState(belief.ee, int(rng.choice(3, p=probs))), model.grasp, rng).reward
        for _ in range(4000)
    ]
    # standard error 30·√(0.7·0.3)/√4000 ≈ 0.22
    assert np.mean(returns) == pytest.approx(values[model.grasp], abs=0.65)
    away = dataclasses.replace(belief, ee=belief.ee + np.array([0.05, 0.0, 0.0]))
    assert np.isnan(model.exact_root_values(away)).all()
    vetoable = SharedAutonomyPOMDP.from_config(load(None, ['model.robot_grasp="vetoable"']))
    assert np.isnan(vetoable.exact_root_values(belief)).all()
