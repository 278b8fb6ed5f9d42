"""The simulated operators that react to the robot (reactive, corrective), and when every
simulated operator asks for the grasp."""

from __future__ import annotations

import numpy as np
import pytest

from sapomdp.autonomy.geometry import directions, goal_points, reached_index
from sapomdp.autonomy.operators import ReactiveOperator, make_operator, wants_grasp
from sapomdp.config import SAConfig, load

STEP = 0.01  # model.step_size, m
PLUS_X, MINUS_X, PLUS_Y = 1, 2, 3  # input indices of +x, −x, +y (geometry.directions)
NO_WAIT = ("operator.reaction_delay=0", "operator.hold_time=0")  # react to the last step, no hold


def _config(*overrides: str) -> SAConfig:
    base = [
        'operator.kind="reactive"',
        'operator.goal="lemon"',
        'operator.initial_goal="lemon"',
        "operator.press_probability=1.0",
        "operator.rationality=0.0001",  # practically the best key
    ]
    return load(None, [*base, *overrides])


def _operator(*overrides: str) -> ReactiveOperator:
    operator = make_operator(_config(*overrides))
    assert isinstance(operator, ReactiveOperator)
    return operator


def _lemon() -> np.ndarray:
    config = _config()
    return goal_points(config)[config.object_names.index("lemon")]


def _presses(operator: ReactiveOperator, positions: list[np.ndarray], seed: int = 0) -> list[int]:
    rng = np.random.default_rng(seed)
    return [operator.act(t, p, rng) for t, p in enumerate(positions)]


def test_reaction_delay_the_operator_reacts_to_the_motion_two_steps_old() -> None:
    lemon = _lemon()
    toward = STEP * (lemon - np.array([0.5, 0, 1])) / np.linalg.norm(lemon - np.array([0.5, 0, 1]))
    p0 = np.array([0.5, 0.0, 1.0])
    # p0 -> p0 (stall), then good, good, bad (away), good, good
    positions = [p0, p0, p0 + toward, p0 + 2 * toward, p0 + toward, p0 + 2 * toward]
    positions.append(p0 + 3 * toward)
    positions.append(p0 + 4 * toward)
    presses = _presses(_operator("operator.hold_time=0.1"), positions)
    # step t judges p[t-3] -> p[t-2]: nothing seen yet (t = 0..2), the stall (t = 3), good
    # (t = 4, 5), the step away (t = 6), good again (t = 7)
    assert [p != 0 for p in presses] == [True, True, True, True, False, False, True, False]


def test_no_delay_reacts_to_the_last_step() -> None:
    p0 = np.array([0.5, 0.0, 1.0])
    lemon = _lemon()
    toward = STEP * (lemon - p0) / np.linalg.norm(lemon - p0)
    positions = [p0, p0 + toward, p0, p0 + toward]
    presses = _presses(_operator("operator.reaction_delay=0", "operator.hold_time=0"), positions)
    assert [p != 0 for p in presses] == [True, False, True, False]


def test_a_pressed_key_is_held_for_the_hold_time() -> None:
    p0 = np.array([0.5, 0.0, 1.0])
    lemon = _lemon()
    toward = STEP * (lemon - p0) / np.linalg.norm(lemon - p0)
    # the robot is seen to move well from step 0 on: without the hold the operator would let go
    positions = [p0 + t * toward for t in range(6)]
    operator = _operator("operator.reaction_delay=0", "operator.hold_time=0.3")
    presses = _presses(operator, positions)
    assert presses[0] != 0 and presses[:3] == [presses[0]] * 3  # held 3 steps
    assert presses[3:] == [0, 0, 0]


def test_straying_provokes_a_key_toward_the_goal() -> None:
    p0 = np.array([0.5, 0.0, 1.0])
    lemon = _lemon()
    away = -STEP * (lemon - p0) / np.linalg.norm(lemon - p0)
    positions = [p0 + t * away for t in range(4)]
    presses = _presses(_operator("operator.reaction_delay=0", "operator.hold_time=0"), positions)
    assert all(p != 0 for p in presses)
    assert presses[1] == PLUS_X  # the lemon lies 0.20 m in +x, 0.16 m in +y, 0.12 m in −z


def test_corrective_operator_counters_the_robot_motion() -> None:
    lemon = _lemon()  # (0.70, 0.16, 0.88)
    start = lemon - np.array([0.0, 0.1, 0.0])  # the lemon lies straight ahead in +y
    # the robot drifts +x (1.5 steps), sideways: the reactive operator presses toward the goal
    # (+y), the corrective one the key that cancels the drift (−x)
    drift = [start, start + np.array([0.015, 0.0, 0.0])]
    corrective = _operator('operator.kind="corrective"', *NO_WAIT)
    assert _presses(corrective, drift)[-1] == MINUS_X
    reactive = _operator(*NO_WAIT)
    assert _presses(reactive, drift)[-1] == PLUS_Y
    # heading away from the goal: the counter is the key toward it
    away = [start, start - np.array([0.0, 0.01, 0.0])]
    corrective = _operator('operator.kind="corrective"', *NO_WAIT)
    assert _presses(corrective, away)[-1] == PLUS_Y


def test_grasp_request_at_the_goal_and_goal_switch() -> None:
    operator = _operator('operator.initial_goal="bowl"', "operator.switch_step=3")
    config = _config()
    goals = goal_points(config)
    bowl, lemon = goals[0], goals[2]
    assert operator.goal_at(2) == 0 and operator.goal_at(3) == 2
    rng = np.random.default_rng(0)
    grasp = len(operator.schedule.directions)
    assert operator.act(0, bowl, rng) == grasp  # at the bowl before the switch
    assert operator.act(1, bowl, rng) == grasp
    assert operator.act(2, bowl, rng) == grasp
    assert operator.act(3, bowl, rng) != grasp  # switched: the bowl is no longer wanted
    assert operator.act(4, lemon, rng) == grasp


def test_memory_restarts_at_step_zero_and_steps_are_in_order() -> None:
    operator = _operator()
    rng = np.random.default_rng(0)
    p0 = np.array([0.5, 0.0, 1.0])
    first = [operator.act(t, p0, rng) for t in range(3)]
    with pytest.raises(ValueError, match="one call per step"):
        operator.act(7, p0, rng)
    rng = np.random.default_rng(0)
    assert [operator.act(t, p0, rng) for t in range(3)] == first  # a new episode, no leak


@pytest.mark.parametrize("kind", ["reactive", "corrective"])
def test_same_seed_same_presses(kind: str) -> None:
    rng = np.random.default_rng(5)
    positions = [np.array([0.5, 0.0, 1.0]) + rng.normal(0, 0.01, 3) for _ in range(40)]
    overrides = (f'operator.kind="{kind}"', "operator.press_probability=0.7")
    a = _presses(_operator(*overrides), positions, seed=3)
    b = _presses(_operator(*overrides), positions, seed=3)
    assert a == b and any(a) and 0 in a


@pytest.mark.parametrize("kind", ["rational", "switching", "reactive", "corrective"])
def test_grasp_asked_only_when_the_goal_is_the_object_the_loop_would_grasp(kind: str) -> None:
    """Clutter: the goal points of the lemon and the bowl are 3.8 cm apart, so a point can lie
    within the 2 cm threshold of both. There the operator moves closer to the lemon first, as
    a person would (the loop grasps the nearest object), and asks for the grasp once the lemon
    is the nearest."""
    config = load(
        "clutter",
        [
            f'operator.kind="{kind}"',
            'operator.goal="lemon"',
            'operator.initial_goal="lemon"',
            "operator.switch_step=0",
            "operator.press_probability=1.0",
            "operator.rationality=0.0001",
        ],
    )
    names = list(config.object_names)
    goals = goal_points(config)
    lemon, bowl = goals[names.index("lemon")], goals[names.index("bowl")]
    threshold = config.model.goal_threshold
    between = (lemon + bowl) / 2.0 + 0.0005 * (bowl - lemon) / np.linalg.norm(bowl - lemon)
    assert np.linalg.norm(between - lemon) <= threshold  # the lemon is within reach ...
    assert reached_index(between, goals, threshold) == names.index("bowl")  # ... the bowl nearer
    operator = make_operator(config)
    grasp = len(directions(config.scene.space))
    key = operator.act(0, between, np.random.default_rng(0))
    assert key not in (0, grasp)
    closer = between + config.model.step_size * directions(config.scene.space)[key]
    assert np.linalg.norm(closer - lemon) < np.linalg.norm(between - lemon)
    assert reached_index(closer, goals, threshold) == names.index("lemon")
    assert operator.act(1, closer, np.random.default_rng(0)) == grasp


def test_wants_grasp_is_the_loops_choice() -> None:
    goals = np.array([[0.0, 0.0, 0.0], [0.03, 0.0, 0.0]])
    at = np.array([0.016, 0.0, 0.0])  # 1.6 cm from goal 0, 1.4 cm from goal 1
    assert not wants_grasp(at, 0, goals, 0.02)
    assert wants_grasp(at, 1, goals, 0.02)
    assert not wants_grasp(np.array([0.1, 0.0, 0.0]), 1, goals, 0.02)  # out of reach
