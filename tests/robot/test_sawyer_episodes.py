"""Headless shared-autonomy episodes on the simulated Sawyer (the paper's scenario): the arm
reaches the object, the grasp is decided in the loop, and the real physics picks it up. (The
switching operator, the paper's default, is tests/robot/test_demo_default.py: ``sapomdp demo``
runs exactly that episode.)"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sapomdp.assembly import run_config
from sapomdp.autonomy.episode import EpisodeResult
from sapomdp.autonomy.geometry import goal_points
from sapomdp.config import load
from sapomdp.robot.robosuite_arm import RobosuiteArm
from sapomdp.robot.video import VideoObserver

pytestmark = pytest.mark.slow

PHASES = ["approach", "descend", "close", "lift"]


def _episode(
    config_path: Path,
    overrides: list[str],
    arm: RobosuiteArm,
    out: Path,
    observers: tuple[VideoObserver, ...] = (),
) -> EpisodeResult:
    config = load(config_path, ["episode.backend=robosuite", *overrides])
    return run_config(config, out, arm=arm, observers=observers)


def _decision_distance(result: EpisodeResult, config_path: Path, goal: str) -> float:
    """Distance (m) from the gripper to ``goal``'s goal point on the step that decided the
    grasp."""
    config = load(config_path)
    decided = next(r for r in result.records if r.grasp is not None)
    point = goal_points(config)[config.object_names.index(goal)]
    return float(np.linalg.norm(np.array(decided.ee_position) - point))


@pytest.mark.parametrize("goal", ["lemon", "bowl", "spoon"])
def test_a_rational_operator_gets_each_object_grasped_and_lifted(
    sawyer: RobosuiteArm, paper_config_path: Path, tmp_path: Path, goal: str
) -> None:
    result = _episode(
        paper_config_path,
        ["operator.kind=rational", f'operator.goal="{goal}"', f'operator.initial_goal="{goal}"'],
        sawyer,
        tmp_path,
    )
    s = result.summary
    assert s.grasped == goal and s.success and not s.wrong_grasp
    assert s.lift_height_m is not None and s.lift_height_m >= 0.05


def test_silent_operator_a_vetoable_pomcp_grasps_the_bowl_itself(
    sawyer: RobosuiteArm, paper_config_path: Path, tmp_path: Path
) -> None:
    # The default model (robot_grasp = "final") does not grasp on the prior alone; the vetoable
    # one does, which is what this test needs: a grasp the robot decides, physically made.
    result = _episode(
        paper_config_path,
        ["operator.kind=silent", 'model.robot_grasp="vetoable"'],
        sawyer,
        tmp_path,
    )
    s = result.summary
    assert s.grasped == "bowl" and s.success and s.user_inputs == 0
    assert s.lift_height_m is not None and s.lift_height_m >= 0.05
    assert _decision_distance(result, paper_config_path, "bowl") <= 0.02 + 1e-9
