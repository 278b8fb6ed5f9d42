"""The IK posture each episode starts from: the grip site where it is asked, pointing down, and
the reset then only holds it (a count of control steps, not a timing)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from sapomdp.robot.robosuite_arm import RobosuiteArm
from sapomdp.robot.site_ik import ORIENTATION_TOLERANCE_RAD, POSITION_TOLERANCE_M, site_posture

pytestmark = pytest.mark.slow


def _site_pose(arm: RobosuiteArm, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    data = mujoco.MjData(arm.mj_model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(arm.mj_model, data)
    site = arm._grip_site
    return data.site_xpos[site].copy(), data.site_xmat[site].reshape(3, 3).copy()


def _arm_qpos_addresses(arm: RobosuiteArm) -> list[int]:
    joints = arm._env.robots[0].joint_indexes
    return [int(arm.mj_model.jnt_qposadr[j]) for j in joints]


@pytest.mark.parametrize("start_ws", [(0.50, 0.0, 1.00), (0.70, 0.20, 0.95), (0.45, -0.25, 0.90)])
def test_the_posture_puts_the_grip_site_at_the_pose(
    sawyer: RobosuiteArm, start_ws: tuple[float, float, float]
) -> None:
    sawyer.reset(np.array([0.50, 0.0, 1.00]))
    model, data = sawyer.mj_model, sawyer.mj_data
    before = data.qpos.copy()
    down = sawyer._down_orientation()
    target = sawyer.frame.to_world(np.array(start_ws))
    addresses = _arm_qpos_addresses(sawyer)
    posture = site_posture(
        model, data.qpos, model.site(sawyer._grip_site).name, target, down, addresses
    )
    assert posture is not None and posture.shape == (len(addresses),)
    np.testing.assert_array_equal(data.qpos, before)  # the input is not touched
    qpos = before.copy()
    qpos[addresses] = posture
    pos, rot = _site_pose(sawyer, qpos)
    assert np.linalg.norm(pos - target) < POSITION_TOLERANCE_M
    angle = np.arccos(np.clip((np.trace(down.T @ rot) - 1.0) / 2.0, -1.0, 1.0))
    assert angle < 2 * ORIENTATION_TOLERANCE_RAD
    for j, q in zip(sawyer._env.robots[0].joint_indexes, posture, strict=True):
        low, high = model.jnt_range[j]
        assert low - 1e-9 <= q <= high + 1e-9


def test_an_unreachable_pose_has_no_posture(sawyer: RobosuiteArm) -> None:
    sawyer.reset(np.array([0.50, 0.0, 1.00]))
    model, data = sawyer.mj_model, sawyer.mj_data
    far = sawyer.frame.to_world(np.array([2.5, 0.0, 1.0]))  # 2 m beyond the arm's reach
    name = model.site(sawyer._grip_site).name
    addresses = _arm_qpos_addresses(sawyer)
    assert site_posture(model, data.qpos, name, far, np.eye(3), addresses) is None


def test_a_reset_starts_at_the_posture_and_only_holds_it(sawyer: RobosuiteArm) -> None:
    """From robosuite's reset posture the Sawyer took 21 control steps to settle at the
    default ee_start (docs/arms.md); from the IK posture, with the gripper command open, 2."""
    steps = 0
    control_step = sawyer._control_step

    def counted() -> None:
        nonlocal steps
        steps += 1
        control_step()

    sawyer._control_step = counted  # type: ignore[method-assign]
    try:
        for start in ([0.50, 0.0, 1.00], [0.70, 0.20, 0.95]):
            steps = 0
            achieved = sawyer.reset(np.array(start))
            assert np.linalg.norm(achieved - start) < 1e-4
            assert steps <= 3, steps
            assert sawyer.gripper_closure() < 0.01
    finally:
        del sawyer._control_step
