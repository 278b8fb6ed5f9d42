"""The loop's continuous operator command (:meth:`SharedControlLoop.step_velocity`) on the
kinematic arm: arbitration with the stick's speed, the continuous belief update, the nearest key
and the command kept in the record; keys keep today's discrete update."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from tests.conftest import kinematic_loop

from sapomdp.autonomy.direction_likelihood import (
    RANDOM_DIRECTION_LOG_DENSITY,
    DirectionLikelihood,
)
from sapomdp.autonomy.run_directory import StepRecord


def test_direct_teleop_moves_by_the_stick_s_speed_share() -> None:
    loop = kinematic_loop('planner.kind="teleop"')
    start = loop.ee_position
    record = loop.step_velocity((0.03, 0.04, 0.0))  # 0.05 m/s: half of full speed 0.1 m/s
    np.testing.assert_allclose(np.array(record.ee_position) - start, [0.003, 0.004, 0.0])
    assert record.operator_input == "+y"  # nearest key
    assert record.operator_velocity == (0.03, 0.04, 0.0)
    fast = loop.step_velocity((1.0, 0.0, 0.0))  # beyond full speed: one step_size
    assert fast.ee_position[0] - record.ee_position[0] == pytest.approx(0.01)


def test_the_belief_scores_the_direction_continuously() -> None:
    # ignore silence: the step's evidence is the direction alone (under the default adaptive
    # silence the filter adds the nearest key's per-mode press factor, ``silence_factors``)
    loop = kinematic_loop('belief.silence="ignore"')
    before = loop.belief
    u = np.array([0.6, 0.8, 0.0])
    record = loop.step_velocity((0.06, 0.08, 0.0))
    loglik = DirectionLikelihood(0.01, 0.01, loop.model.space).log_likelihood(
        before.ee, u, 1.0, before.positions
    )
    expected = loop.belief_filter.updater.update_with_evidence(
        before, np.array(record.ee_position), loglik, RANDOM_DIRECTION_LOG_DENSITY
    )
    np.testing.assert_array_equal(loop.belief.log_joint, expected.log_joint)


def test_keys_keep_today_s_discrete_update() -> None:
    loop = kinematic_loop()
    before = loop.belief
    record = loop.step(1)
    expected = loop.belief_filter.updater.update(before, np.array(record.ee_position), 1)
    np.testing.assert_array_equal(loop.belief.log_joint, expected.log_joint)
    assert "operator_velocity" not in record.to_json()


def test_zero_command_is_no_input_and_bad_ones_are_refused() -> None:
    loop = kinematic_loop()
    before = loop.belief
    record = loop.step_velocity((0.0, 0.0, 0.0))
    assert record.operator_input == "none"
    expected = loop.belief_filter.updater.update(before, np.array(record.ee_position), 0)
    np.testing.assert_array_equal(loop.belief.log_joint, expected.log_joint)
    with pytest.raises(ValueError, match="finite"):
        loop.step_velocity((math.nan, 0.0, 0.0))


def test_2d_drops_the_vertical_component() -> None:
    loop = kinematic_loop('scene.space="2d"', 'planner.kind="teleop"')
    record = loop.step_velocity((0.0, 0.0, 0.1))
    assert record.operator_input == "none"
    record = loop.step_velocity((0.1, 0.0, 0.1))
    assert record.operator_input == "+x" and record.ee_position[2] == 1.0


def test_the_record_keeps_the_command_through_json() -> None:
    loop = kinematic_loop()
    record = loop.step_velocity((0.1, 0.1, -0.0123456789012345))
    line = json.loads(json.dumps(record.to_json()))
    assert StepRecord.from_json(line).operator_velocity == record.operator_velocity


def test_under_adaptive_silence_a_held_stick_is_one_press() -> None:
    # The stick's first step decides *when* the operator pressed: it carries the silence
    # model's factor. Every later step of the hold is its direction alone, whichever key is
    # nearest, until the stick returns to rest.
    loop = kinematic_loop('belief.silence="adaptive"')
    updater = loop.belief_filter.updater
    first = loop.step_velocity((0.1, 0.1, 0.0))
    pressed = loop.belief
    assert pressed.held_key == loop.model.action_names().index(first.operator_input)
    turned = loop.step_velocity((0.1, -0.1, 0.0))  # nearest key changes: still the same press
    loglik = DirectionLikelihood(0.01, 0.01, loop.model.space).log_likelihood(
        pressed.ee, np.array([1.0, -1.0, 0.0]) / math.sqrt(2.0), 1.0, pressed.positions
    )
    expected = updater.update_with_evidence(
        pressed, np.array(turned.ee_position), loglik, RANDOM_DIRECTION_LOG_DENSITY
    )
    np.testing.assert_array_equal(loop.belief.log_joint, expected.log_joint)
    assert loop.belief.held_key == pressed.held_key and loop.belief.hold_left > 0
    loop.step_velocity((0.0, 0.0, 0.0))  # released
    assert loop.belief.held_key == 0


def test_a_stick_held_at_the_goal_the_robot_heads_for_concentrates_the_belief() -> None:
    # The ROS tutorial's diagonal Twist toward the lemon (docs/tutorials/ros.md), on the
    # kinematic arm with the person-facing defaults: under adaptive silence the lemon passes
    # 0.99 within 2 s of holding (the reactive kind does not read the hold as "the robot is
    # not heading to my goal" once per step).
    loop = kinematic_loop('arbitration.assist_from="first_input"')
    lemon = loop.names.index("lemon")
    peak = 0.0
    for _ in range(20):
        loop.step_velocity((0.1, 0.1, 0.0))
        peak = max(peak, float(loop.belief.probs[lemon]))
    assert peak > 0.99
