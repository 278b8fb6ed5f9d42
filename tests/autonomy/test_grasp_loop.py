"""The commit decision in the loop: who may grasp, where, and what the belief learns from a
grasp request (kinematic arm, real loop and planners)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.conftest import kinematic_loop

from sapomdp.assembly import build
from sapomdp.autonomy.grasp import GraspOutcome
from sapomdp.autonomy.likelihood import GRASP_MISTAKE, grasp_request_log_likelihood
from sapomdp.autonomy.loop import SharedControlLoop
from sapomdp.config import SAConfig, load

KINEMATIC = 'episode.backend="kinematic"'


#: The goal points (object + hover height) of the paper's bowl, spoon and lemon, m.
AT = {0: "[0.62, -0.15, 0.88]", 1: "[0.48, 0.2, 0.86]", 2: "[0.7, 0.16, 0.88]"}


def _loop(*overrides: str, at: int | None = None) -> SharedControlLoop:
    start = () if at is None else (f"scene.ee_start={AT[at]}",)
    return kinematic_loop(*start, *overrides)


def test_a_grasp_request_within_reach_is_obeyed_even_in_direct_teleop() -> None:
    loop = _loop('planner.kind="teleop"', at=2)  # over the lemon
    record = loop.step(loop.model.grasp, true_goal=2)
    assert record.grasp == "lemon" and record.operator_input == "grasp" and loop.finished
    assert list(loop.grasp_records(2)) == []  # the kinematic arm grasps symbolically
    assert loop.grasp_result == GraspOutcome("lemon", lift_height_m=None, held=True)
    with pytest.raises(RuntimeError, match="reset"):
        loop.step(0)


def test_a_grasp_request_out_of_reach_is_ignored_and_said_so() -> None:
    loop = _loop('planner.kind="teleop"')
    before = loop.ee_position
    record = loop.step(loop.model.grasp)
    assert record.grasp is None and record.grasp_ignored and not loop.finished
    np.testing.assert_array_equal(loop.ee_position, before)  # a grasp request moves nothing


def test_direct_teleop_never_grasps_on_its_own() -> None:
    loop = _loop('planner.kind="teleop"', at=0)
    for _ in range(20):
        assert loop.step(0).grasp is None
    assert not loop.finished


def test_a_move_key_overrides_the_robots_grasp() -> None:
    loop = _loop('planner.kind="hindsight"', "model.default_goal_prior=0.99", at=0)
    assert loop.model.action_names()[loop.planned_action] == "grasp"
    record = loop.step(1)  # +x: the operator steers away
    assert record.grasp is None and record.robot_action == "grasp"
    assert record.ee_position[0] > loop.model.environment.goals[0][0]


def test_the_grasp_request_is_strong_evidence_for_the_nearest_object() -> None:
    loop = _loop('model.prior="uniform"', 'planner.kind="teleop"', at=1)  # over the spoon
    record = loop.step(loop.model.grasp, true_goal=1)
    assert record.grasp == "spoon"
    # from uniform to 0.96: the 10 % inconsistent mode, in which a press says nothing, holds
    # the rest (a consistent operator: 1/(1 + 2·GRASP_MISTAKE) = 0.998)
    assert record.belief["spoon"] > 0.95
    assert record.belief["bowl"] < 0.03 and record.belief["lemon"] < 0.03


@settings(max_examples=50, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(0, 2)), min_size=1, max_size=12
    ),
    st.floats(0.001, 0.5),
    st.integers(0, 11),
)
def test_grasp_evidence_is_finite_and_singles_out_one_goal(
    goals: list[tuple[float, float, float]], threshold: float, pick: int
) -> None:
    points = np.array(goals)
    ee = points[pick % len(points)]
    loglik = grasp_request_log_likelihood(ee, points, threshold)
    assert np.isfinite(loglik).all()
    assert (loglik == 0.0).sum() >= 1
    if len(points) > 1 and (loglik < 0).any():
        assert (loglik == 0.0).sum() == 1 and np.allclose(loglik[loglik < 0], np.log(GRASP_MISTAKE))


def test_simulated_operators_request_the_grasp_at_their_goal() -> None:
    config = load(None, [KINEMATIC, 'operator.kind="rational"', 'operator.goal="spoon"'])
    run = build(config)
    goal = run.model.environment.goals[1]
    rng = np.random.default_rng(0)
    presses = [run.operator.act(0, goal, rng) for _ in range(200)]
    assert set(presses) == {0, run.model.grasp}  # none, or the grasp request
    assert abs(presses.count(run.model.grasp) / 200 - SAConfig().operator.press_probability) < 0.1
