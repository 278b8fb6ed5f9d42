"""Every robosuite arm reaches, grasps and lifts the paper's objects on MuJoCo's contact physics
(but for the misses in :data:`NOT_LIFTED`, pinned so that a change shows).

One test per arm, sharing one arm build across its three episodes (a build is seconds): a
rational operator steers to each object in turn from a start 5 cm behind and 5 cm above its
goal point (the steering is the Sawyer's tests'; what depends on the arm is the reach and the
grasp) and asks for the grasp there; the teleop planner keeps planning out of the way. The
Sawyer's own episodes (POMCP, from ``scene.ee_start``) are in ``test_sawyer_episodes.py``, its
gripper's measured geometry in ``test_robosuite_arm.py``.
"""

from __future__ import annotations

from pathlib import Path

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
        {"bowl"},
        "robosuite's JACO hand pinches the bowl's rim with point fingertips at 0.3 N m each and "
        "the bowl's weight 7 cm off the pinch turns it out during the lift",
    ),
}
ARMS = [robot for robot in RobotName if robot is not RobotName.SAWYER]
#: Where each episode starts, from the object's goal point, m (workspace frame).
START_FROM_GOAL = (-0.05, 0.0, 0.05)


@pytest.mark.parametrize("robot", ARMS)
def test_a_rational_operator_gets_each_object_lifted(
    robot: RobotName, paper_config_path: Path, tmp_path: Path
) -> None:
    base = load(paper_config_path, [f'robot.name="{robot.value}"'])
    arm = RobosuiteArm.from_config(base, render_size=(160, 120))
    lifted: dict[str, float] = {}
    try:
        # The arm's own geometry, not the Sawyer's: the fingertips clear the table by 2 mm as
        # deep as they reach before the pads meet the object.
        table_top = arm.frame.to_workspace((0.0, 0.0, 0.8))[2]
        for goal in OBJECTS:
            floor = arm.grasp_floor_ws(goal) - table_top - 0.002
            assert 0.0 < floor <= arm.gripper.tip_depth_m + 1e-12
            position = next(o.position for o in base.scene.objects if o.name == goal)
            start = [p + d for p, d in zip(position, START_FROM_GOAL, strict=True)]
            start[2] += base.scene.hover_height
            config = load(
                paper_config_path,
                [
                    f'robot.name="{robot.value}"',
                    "episode.backend=robosuite",
                    f"scene.ee_start={start}",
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
