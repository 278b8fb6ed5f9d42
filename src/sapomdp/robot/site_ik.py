"""Inverse kinematics of one site: the joint posture that puts it at a pose (mink).

:meth:`~sapomdp.robot.robosuite_arm.RobosuiteArm.reset` starts each episode from the posture
this finds for ``ee_start`` instead of driving the arm there through the controller from
robosuite's reset posture (10–35 control steps of physics per episode, about 12 % of a Sawyer
episode's time; docs/arms.md). mink (a robosuite dependency) solves the differential IK as a
small QP per iteration with quadprog; from a nearby posture it converges in 3–4 iterations.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: Position and orientation errors within which the posture counts as found, m and rad.
POSITION_TOLERANCE_M = 1e-6
ORIENTATION_TOLERANCE_RAD = 1e-5
#: Iterations before giving up (from robosuite's reset postures 3–4 are needed).
MAX_ITERATIONS = 100


def site_posture(
    model: Any,
    qpos: NDArray[np.float64],
    site_name: str,
    pos_world: NDArray[np.float64],
    rot_world: NDArray[np.float64],
    qpos_addresses: Sequence[int],
) -> NDArray[np.float64] | None:
    """The joint positions (at ``qpos_addresses``, rad) that put site ``site_name`` at
    ``pos_world`` (m, world frame) with rotation ``rot_world`` (3×3, world from site), found
    from ``qpos`` (the model's whole ``qpos``, unchanged) within the joint limits; ``None``
    if no posture within tolerance was found in :data:`MAX_ITERATIONS` (out of reach)."""
    import mink

    configuration = mink.Configuration(model, q=_within_limits(model, qpos))
    task = mink.FrameTask(site_name, "site", position_cost=1.0, orientation_cost=1.0)
    task.set_target(
        mink.SE3.from_rotation_and_translation(
            mink.SO3.from_matrix(np.asarray(rot_world, dtype=np.float64)),
            np.asarray(pos_world, dtype=np.float64),
        )
    )
    limits = [mink.ConfigurationLimit(model)]
    for _ in range(MAX_ITERATIONS):
        error = task.compute_error(configuration)
        if (
            float(np.linalg.norm(error[:3])) < POSITION_TOLERANCE_M
            and float(np.linalg.norm(error[3:])) < ORIENTATION_TOLERANCE_RAD
        ):
            return np.array(configuration.q[list(qpos_addresses)], dtype=np.float64)
        # dt = 1: each QP step is the full Gauss-Newton step toward the target (damped).
        velocity = mink.solve_ik(configuration, [task], 1.0, "quadprog", 1e-6, limits=limits)
        configuration.integrate_inplace(velocity, 1.0)
    return None


def _within_limits(model: Any, qpos: NDArray[np.float64]) -> NDArray[np.float64]:
    """``qpos`` with every limited hinge and slide joint clipped into its range: a gripper's
    coupled finger joints rest up to 0.01 outside theirs (the Robotiq 2F-85), which mink would
    log as a warning at every iteration; they do not move the site."""
    import mujoco

    q = np.array(qpos, dtype=np.float64)
    for j in range(model.njnt):
        if model.jnt_limited[j] and model.jnt_type[j] in (
            mujoco.mjtJoint.mjJNT_HINGE,
            mujoco.mjtJoint.mjJNT_SLIDE,
        ):
            address = int(model.jnt_qposadr[j])
            low, high = model.jnt_range[j]
            q[address] = min(max(q[address], float(low)), float(high))
    return q
