"""The external arm publishes velocities and returns the poses that arrive (threads, no ROS)."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from sapomdp.errors import UserError
from sapomdp.ros.bridge import Vec3
from sapomdp.ros.external_arm import ExternalArm


def _arm(sent: list[Vec3], first_pose_timeout_s: float = 60.0) -> ExternalArm:
    """An arm that waits up to 60 s for a pose (it returns as soon as one arrives: the timer
    thread delivering it may be late on a loaded machine)."""
    return ExternalArm(sent.append, 0.1, 60.0, threading.Event(), first_pose_timeout_s)


def test_apply_publishes_the_velocity_and_waits_for_a_fresh_pose() -> None:
    sent: list[Vec3] = []
    arm = _arm(sent)
    arm.on_pose((0.5, 0.0, 1.0))
    np.testing.assert_allclose(arm.reset(np.zeros(3)), [0.5, 0.0, 1.0])  # where the arm is
    # The arm answers the command from another thread, as the pose subscriber would.
    timer = threading.Timer(0.05, arm.on_pose, args=((0.51, 0.0, 1.0),))
    timer.start()
    pose = arm.apply(np.array([0.01, 0.0, -0.02]))
    timer.join()
    np.testing.assert_allclose(pose, [0.51, 0.0, 1.0])
    np.testing.assert_allclose(sent[-1], (0.1, 0.0, -0.2))  # m/s = displacement / dt
    np.testing.assert_allclose(arm.ee_position(), [0.51, 0.0, 1.0])
    arm.close()
    assert sent[-1] == (0.0, 0.0, 0.0)


def test_without_a_pose_reset_is_a_user_error() -> None:
    arm = _arm([], first_pose_timeout_s=0.05)
    with pytest.raises(UserError, match="no end-effector pose arrived"):
        arm.reset(np.zeros(3))
    with pytest.raises(RuntimeError, match="no end-effector pose"):
        arm.ee_position()
