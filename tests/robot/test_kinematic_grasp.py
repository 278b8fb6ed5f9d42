"""The kinematic arm grasps symbolically."""

from __future__ import annotations

import numpy as np
import pytest

from sapomdp.autonomy.grasp import GraspingArm, GraspOutcome
from sapomdp.robot.kinematic import KinematicArm


def test_symbolic_grasp_takes_no_steps_and_holds() -> None:
    arm = KinematicArm(np.zeros(3), np.full(3, 2.0), max_step=0.01)
    assert isinstance(arm, GraspingArm)
    with pytest.raises(RuntimeError, match="no finished grasp"):
        arm.grasp_outcome()
    assert list(arm.grasp_steps("lemon")) == []
    assert arm.grasp_outcome() == GraspOutcome("lemon", lift_height_m=None, held=True)
    arm.reset(np.ones(3))
    with pytest.raises(RuntimeError, match="no finished grasp"):
        arm.grasp_outcome()
