"""Every robosuite arm reaches, grasps and lifts the paper's objects on MuJoCo's contact physics
(but for the misses in :data:`NOT_LIFTED`, pinned so that a change shows).

One test per arm, sharing one arm build across its three episodes (a build is seconds): a
rational operator steers to each object in turn and asks for the grasp there; the teleop planner
keeps planning out of the way (the planners are tested on the Sawyer, and do not depend on the
arm). The Sawyer's own episodes (POMCP) are in ``test_sawyer_episodes.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sapomdp.assembly import run_config
from sapomdp.config import RobotName, load
from sapomdp.errors import UserError
from sapomdp.robot.robosuite_arm import RobosuiteArm

pytestmark = pytest.mark.slow

OBJECTS = ("bowl", "spoon", "lemon")
#: What each arm does not lift today, and why (docs/arms.md, "Where an arm falls short"). The
#: test asserts exactly the rest is lifted, so a fix (or a new failure) shows here.
NOT_LIFTED = {
    RobotName.JACO: (
        {"bowl", "spoon"},
        "robosuite's JACO hand: its hinged fingers curl 2.6 cm below the grip site, so it closes "
        "over the 3 mm spoon handle, and its 0.3 N m finger force lets the bowl slip",
    ),
    RobotName.IIWA: (
        {"spoon"},
        "the Robotiq 2F-140's pads tilt as they close and the 3 mm spoon handle turns out",
    ),
}
ARMS = [robot for robot in RobotName if robot is not RobotName.SAWYER]


@pytest.mark.parametrize("robot", ARMS)
def test_a_rational_operator_gets_each_object_lifted(
    robot: RobotName, paper_config_path: Path, tmp_path: Path
) -> None:
    base = load(paper_config_path, [f'robot.name="{robot.value}"'])
    arm = RobosuiteArm.from_config(base, render_size=(160, 120))
    lifted: dict[str, float] = {}
    try:
        # The arm's own geometry, not the Sawyer's: the fingertips clear the table by 2 mm.
        table_top = arm.frame.to_workspace((0.0, 0.0, 0.8))[2]
        assert arm._grasp_low[2] == pytest.approx(table_top + arm.gripper.tip_depth_m + 0.002)
        for goal in OBJECTS:
            config = load(
                paper_config_path,
                [
                    f'robot.name="{robot.value}"',
                    "episode.backend=robosuite",
                    "operator.kind=rational",
                    f'operator.goal="{goal}"',
                    f'operator.initial_goal="{goal}"',
                    "planner.kind=teleop",
                ],
            )
            result = run_config(config, tmp_path / goal, arm=arm)
            s = result.summary
            if s.grasped == goal and s.success and s.lift_height_m is not None:
                lifted[goal] = s.lift_height_m
    finally:
        arm.close()
    missed, why = NOT_LIFTED.get(robot, (set(), ""))
    expected = [g for g in OBJECTS if g not in missed]
    assert sorted(g for g, h in lifted.items() if h >= 0.05) == sorted(expected), (lifted, why)


def test_an_object_beyond_the_arms_reach_is_one_line() -> None:
    # The table's far corner: 1.11 m from the Panda's shoulder, which reaches 1.08 m.
    with pytest.raises(UserError, match=r"'cup' at \[0\.95, 0\.39, 0\.82\] m is out of the Panda"):
        RobosuiteArm({"cup": (0.95, 0.39, 0.82)}, robot="Panda")


def test_an_object_wider_than_the_open_fingers_is_one_line() -> None:
    box = '[{name="box", position=[0.6, 0, 0.83], model="can", scale=1.2}]'
    spec = load(
        None, [f"scene.objects={box}", 'scene.default_goal="box"', "operator.kind=silent"]
    ).scene.objects[0]
    wide = r"'box' is 6\.\d cm wide where it is grasped \(along y\); the Sawyer's gripper opens"
    with pytest.raises(UserError, match=wide):
        RobosuiteArm({"box": spec.position}, object_specs={"box": spec})


def test_each_arm_measures_its_own_gripper(sawyer: RobosuiteArm) -> None:
    g = sawyer.gripper
    # The Rethink gripper's model: pads from 1.0 cm below the grip site 3.3 cm up, the
    # fingertips 1.4 cm below it, 5.9 cm between the open pads.
    assert g.pad_depth_m == pytest.approx(0.010, abs=5e-4)
    assert g.pad_length_m == pytest.approx(0.033, abs=5e-4)
    assert g.tip_depth_m == pytest.approx(0.014, abs=5e-4)
    assert g.opening_m == pytest.approx(0.059, abs=1e-3)
    assert 1.0 < g.reach_m < 1.3
    np.testing.assert_allclose(sawyer.gripper_z_axis_world(), (0.0, 0.0, -1.0), atol=0.03)
