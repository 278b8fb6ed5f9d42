"""Every robosuite arm reaches, grasps and lifts the paper's objects on MuJoCo's contact physics.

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
from sapomdp.robot.kitchen_objects import BowlObject, LemonObject, SpoonObject
from sapomdp.robot.robosuite_arm import RobosuiteArm

pytestmark = pytest.mark.slow

OBJECTS = ("bowl", "spoon", "lemon")
ARMS = [robot for robot in RobotName if robot is not RobotName.SAWYER]
#: Where each episode starts, from the object's goal point, m (workspace frame).
START_FROM_GOAL = (-0.05, 0.0, 0.05)


@pytest.mark.parametrize("robot", ARMS)
def test_a_rational_operator_gets_each_object_lifted(
    robot: RobotName, paper_config_path: Path, tmp_path: Path
) -> None:
    base = load(paper_config_path, [f'robot.name="{robot.value}"'])
    arm = RobosuiteArm.from_config(base, render_size=(160, 120))
    # Only the JACO hand's fingers are hinged, and only they take the bowl deep (docs/arms.md).
    assert arm.gripper.hinged is (robot is RobotName.JACO)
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
    assert sorted(g for g, h in lifted.items() if h >= 0.05) == sorted(OBJECTS), lifted


def test_hinged_fingers_take_the_bowl_down_its_steep_wall() -> None:
    bowl = BowlObject("bowl")
    x, y, z = bowl.pad_point_obj
    # The default bowl: 6 cm tall about its origin, the shoulder 3.5 cm above its bottom.
    assert bowl.deep_pad_point_obj == (x, y, pytest.approx(-0.03 + 0.035 + 0.001))
    assert z - bowl.deep_pad_point_obj[2] == pytest.approx(0.012)
    # Taken across its whole rim (the compact bowl), and the other objects: no deeper grasp.
    compact = BowlObject.compact("dip", 0.04)
    for obj in (compact, SpoonObject("spoon"), LemonObject("lemon")):
        assert obj.deep_pad_point_obj == obj.pad_point_obj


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
