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
    # Silence says nothing here (``ignore``): under the default adaptive silence a silent
    # operator over the bowl is evidence against it (a reactive one would ask for the grasp),
    # the belief falls to 0.50 and the robot rightly waits (docs/adaptive-silence.md §5). And
    # a wrong grasp costs what a right one gains (P = R = 10): at the default P = 20 even the
    # vetoable model waits at b = 0.6.
    result = _episode(
        paper_config_path,
        [
            "operator.kind=silent",
            'model.robot_grasp="vetoable"',
            'belief.silence="ignore"',
            "model.wrong_goal_penalty=10.0",
        ],
        sawyer,
        tmp_path,
    )
    s = result.summary
    assert s.grasped == "bowl" and s.success and s.user_inputs == 0
    assert s.lift_height_m is not None and s.lift_height_m >= 0.05
    assert _decision_distance(result, paper_config_path, "bowl") <= 0.02 + 1e-9


def _push(arm: RobosuiteArm, name: str, by_ws: np.ndarray) -> None:
    """Move object ``name``'s free joint by ``by_ws`` (m, workspace frame), at rest: a push
    between two control steps."""
    import mujoco

    model, data = arm.mj_model, arm.mj_data
    body = model.body(arm._object_bodies[name])
    joint = int(model.body_jntadr[body.id])
    qpos, qvel = int(model.jnt_qposadr[joint]), int(model.jnt_dofadr[joint])
    p = arm.object_positions_ws()[name]
    data.qpos[qpos : qpos + 3] += arm.frame.to_world(p + by_ws) - arm.frame.to_world(p)
    data.qvel[qvel : qvel + 6] = 0.0
    mujoco.mj_forward(model, data)


def test_a_pushed_goal_object_is_grasped_where_it_is(
    sawyer: RobosuiteArm, paper_config_path: Path, tmp_path: Path
) -> None:
    """The bowl, the operator's goal, is pushed 10 cm mid-episode; the operator steers to where
    it is now (the largest remaining axis, then the grasp request). The planner's goal point
    moves with it (episode.jsonl records it), the grasp is decided there and the physics lifts
    the bowl at its new place."""
    from sapomdp.assembly import build
    from sapomdp.autonomy.geometry import greedy_direction
    from sapomdp.autonomy.run_directory import RunWriter, read_steps

    config = load(paper_config_path, ["episode.backend=robosuite"])
    push, push_at = np.array([0.0, -0.10, 0.0]), 5
    hover = np.array([0.0, 0.0, config.scene.hover_height])
    configured = goal_points(config)[0]  # the bowl's
    writer = RunWriter(tmp_path, config)
    with build(config, arm=sawyer) as run:
        loop = run.loop()
        model = loop.model
        for t in range(config.episode.max_steps):
            if t == push_at:
                _push(sawyer, "bowl", push)
            ee = loop.ee_position
            live = sawyer.object_positions_ws()["bowl"] + hover
            at_bowl = loop.model.reached(ee) == 0 and np.linalg.norm(live - ee) < 0.02
            key = model.grasp if at_bowl else greedy_direction(ee, live, model.directions, 0.01)
            writer.write_step(loop.step(int(key), true_goal=0))
            if loop.finished:
                for record in loop.grasp_records(0):
                    writer.write_step(record)
                break
        outcome = loop.grasp_result
    writer.close()
    records = read_steps(tmp_path)
    assert all(r.goal_points is None for r in records[:push_at])  # nothing moved: as before
    moved = [r.goal_points for r in records[push_at:] if r.grasp_phase is None]
    assert moved and all(g is not None for g in moved)
    for points in moved:  # the planner's goal point is where the bowl was pushed to
        assert points is not None
        assert np.linalg.norm(np.array(points["bowl"]) - (configured + push)) < 0.01
    decided = next(r for r in records if r.grasp is not None)
    assert decided.grasp == "bowl"
    assert np.linalg.norm(np.array(decided.ee_position) - (configured + push)) < 0.025
    assert np.linalg.norm(np.array(decided.ee_position) - configured) > 0.07
    assert outcome is not None and outcome.object_name == "bowl" and outcome.held
    assert outcome.lift_height_m is not None and outcome.lift_height_m >= 0.05
    bowl = sawyer.object_positions_ws()["bowl"]
    np.testing.assert_allclose(bowl[:2], (configured + push)[:2], atol=0.03)  # lifted there
