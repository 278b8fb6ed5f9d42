"""The loop's hook for an agent outside it (the Gymnasium environment): ``robot_action``
replaces the planned action for one step, as an action index or a continuous direction."""

from __future__ import annotations

import numpy as np
import pytest
from tests.conftest import kinematic_loop

from sapomdp.autonomy.loop import CONTINUOUS


def test_an_action_index_replaces_the_plan_for_one_step() -> None:
    loop = kinematic_loop()
    start = loop.ee_position
    record = loop.step(0, robot_action=2)  # -x, whatever the planner chose
    assert record.robot_action == "-x"
    np.testing.assert_allclose(loop.ee_position - start, [-0.01, 0.0, 0.0])
    pressed = loop.step(3, robot_action=2)  # the operator presses +y: the fixed blend
    np.testing.assert_allclose(pressed.command, [-0.003, 0.007, 0.0])


def test_a_direction_is_a_continuous_motion() -> None:
    loop = kinematic_loop()
    start = loop.ee_position
    record = loop.step(0, robot_action=np.array([0.6, 0.0, -0.8]))
    assert record.robot_action == CONTINUOUS and record.grasp is None
    np.testing.assert_allclose(loop.ee_position - start, [0.006, 0.0, -0.008])


def test_the_grasp_action_grasps_within_reach() -> None:
    loop = kinematic_loop("scene.ee_start=[0.7, 0.16, 0.88]")  # over the lemon
    record = loop.step(0, robot_action=loop.model.grasp)
    assert record.grasp == "lemon" and loop.finished


@pytest.mark.parametrize("bad", [8, -1, np.array([1.0, 1.0, 0.0]), np.array([np.nan, 0, 0])])
def test_invalid_robot_actions_are_refused(bad: object) -> None:
    with pytest.raises(ValueError, match="robot"):
        kinematic_loop().step(0, robot_action=bad)  # type: ignore[arg-type]
