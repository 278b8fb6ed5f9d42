"""The robosuite Sawyer moves where it is commanded, stays in its box and renders."""

from __future__ import annotations

import numpy as np
import pytest

from sapomdp.autonomy.arm import ArmBackend, RenderableArm
from sapomdp.errors import UserError
from sapomdp.robot.robosuite_arm import RobosuiteArm
from sapomdp.robot.video import belief_tint

pytestmark = pytest.mark.slow

START = np.array([0.50, 0.0, 1.00])


def _pointing_down(arm: RobosuiteArm, max_deg: float = 2.0) -> bool:
    z_axis = arm.gripper_z_axis_world()
    return float(np.degrees(np.arccos(-z_axis[2]))) < max_deg


def test_implements_the_protocols(sawyer: RobosuiteArm) -> None:
    assert isinstance(sawyer, ArmBackend)
    assert isinstance(sawyer, RenderableArm)


def test_reset_reaches_the_start_pointing_down(sawyer: RobosuiteArm) -> None:
    achieved = sawyer.reset(START)
    assert np.linalg.norm(achieved - START) < 1e-3
    np.testing.assert_allclose(sawyer.ee_position(), achieved)
    assert _pointing_down(sawyer)


def test_moves_where_commanded(sawyer: RobosuiteArm) -> None:
    sawyer.reset(START)
    step = np.array([0.006, -0.008, -0.004])  # 1.08 cm per 0.1 s step
    for _ in range(20):
        achieved = sawyer.apply(step)
        # OSC tracking lag while moving at ~11 cm/s: about 1.5 cm
        assert np.linalg.norm(achieved - sawyer.target_position) < 0.03
    for _ in range(15):
        achieved = sawyer.apply(np.zeros(3))
    np.testing.assert_allclose(sawyer.target_position, START + 20 * step, atol=1e-9)
    assert np.linalg.norm(achieved - (START + 20 * step)) < 0.003
    assert _pointing_down(sawyer)


def test_stays_above_the_table_and_in_the_workspace(sawyer: RobosuiteArm) -> None:
    sawyer.reset(START)
    for _ in range(40):
        achieved = sawyer.apply(np.array([0.0, 0.0, -0.02]))
    floor = 0.8 + sawyer.table_clearance
    assert sawyer.target_position[2] == pytest.approx(floor)
    assert achieved[2] > floor - 0.005
    # Beyond the workspace edge the target is clipped to the box.
    sawyer.apply(np.array([0.0, -5.0, 0.0]))
    assert sawyer.target_position[1] >= sawyer.workspace_low[1]
    assert (sawyer.ee_position() >= sawyer.workspace_low).all()
    assert (sawyer.ee_position() <= sawyer.workspace_high).all()


def test_target_does_not_run_away_from_the_arm(sawyer: RobosuiteArm) -> None:
    sawyer.reset(START)
    achieved = sawyer.apply(np.array([0.3, 0.0, 0.0]))  # far more than one step
    assert np.linalg.norm(sawyer.target_position - achieved) <= sawyer.max_lead + 0.02


def test_rejects_bad_commands(sawyer: RobosuiteArm) -> None:
    sawyer.reset(START)
    with pytest.raises(ValueError, match="3 finite numbers"):
        sawyer.apply(np.array([0.0, np.nan, 0.0]))
    with pytest.raises(UserError, match="outside the Sawyer's box"):
        sawyer.reset(np.array([0.5, 0.0, 0.81]))  # into the table


def test_render_tints_objects_and_draws_text(sawyer: RobosuiteArm) -> None:
    sawyer.reset(START)
    grey = sawyer.render_frame({n: belief_tint(0.0) for n in sawyer.objects_ws}, [])
    green = sawyer.render_frame({n: belief_tint(1.0) for n in sawyer.objects_ws}, ["lemon 1.0"])
    assert grey.shape == (240, 320, 3) and grey.dtype == np.uint8
    g_minus_r = green[..., 1].astype(int) - green[..., 0].astype(int)
    assert (g_minus_r > 80).sum() > (grey[..., 1].astype(int) - grey[..., 0] > 80).sum() + 50
    sawyer.clear_tints()


def test_objects_must_be_on_the_table() -> None:
    with pytest.raises(UserError, match="not on the robosuite table"):
        RobosuiteArm({"bowl": (1.5, 0.0, 0.83)})


def test_2d_mode_keeps_the_height() -> None:
    arm = RobosuiteArm({"lemon": (0.70, 0.16, 0.835)}, space="2d")
    try:
        arm.reset(START)
        for _ in range(10):
            achieved = arm.apply(np.array([0.01, 0.0, -0.01]))
        assert achieved[2] == pytest.approx(START[2], abs=0.004)
        assert achieved[0] > START[0] + 0.07
    finally:
        arm.close()


def test_the_arm_measures_its_own_gripper(sawyer: RobosuiteArm) -> None:
    g = sawyer.gripper
    # The Rethink gripper's model: pads from 1.0 cm below the grip site 3.3 cm up, the
    # fingertips 1.4 cm below it, 5.9 cm between the open pads; parallel fingers reach no
    # deeper while closing, so a grasp of any width keeps the same floor.
    assert g.pad_depth_m == pytest.approx(0.010, abs=5e-4)
    assert g.pad_length_m == pytest.approx(0.033, abs=5e-4)
    assert g.tip_depth_m == pytest.approx(0.014, abs=5e-4)
    assert g.opening_m == pytest.approx(0.062, abs=1e-3)  # fully open (the command ramped)
    assert g.closing[0][0] == pytest.approx(g.opening_m) and g.closing[-1][0] < 0.02
    for width in (0.02, 0.04):
        assert g.tip_depth_until(width) == pytest.approx(g.tip_depth_m, abs=5e-4)
    assert 1.0 < g.reach_m < 1.3
    np.testing.assert_allclose(sawyer.gripper_z_axis_world(), (0.0, 0.0, -1.0), atol=0.03)
    # each open finger's footprint: 1 cm wide (along x), from the pad's inner face (3.0 cm
    # from the grip site) out to the finger's back (4.5 cm), one on either side along y
    (left, right) = sorted(g.finger_footprints, key=lambda f: f[2])
    assert left[1] - left[0] == pytest.approx(0.010, abs=1e-3)
    assert left[3] == pytest.approx(-0.031, abs=1e-3) and left[2] == pytest.approx(-0.046, abs=1e-3)
    assert right[2] == pytest.approx(0.031, abs=1e-3) and right[3] == pytest.approx(0.046, abs=1e-3)
    # the paper's objects are far apart: no grasp turns the fingers
    assert all(sawyer.grasp_turn_rad(name) == 0.0 for name in sawyer.objects_ws)


def test_lean_controllers_keep_the_trajectory_bit_for_bit(sawyer: RobosuiteArm) -> None:
    # robosuite's controllers as they are against the lean ones (sapomdp.robot.robosuite_speed):
    # moves, then the gripper closing, must give the same joint state to the last bit
    as_is = RobosuiteArm(dict(sawyer.objects_ws), render_size=(320, 240), lean_controllers=False)
    try:
        for arm in (sawyer, as_is):
            arm.reset(START)
        assert type(sawyer._controller) is not type(as_is._controller)  # the lean one is patched
        for k in range(12):
            moves = [
                arm.apply(np.array([0.01, 0.004 * (-1) ** (k // 4), -0.005]))
                for arm in (sawyer, as_is)
            ]
            np.testing.assert_array_equal(moves[0], moves[1])
        for _ in range(6):
            for arm in (sawyer, as_is):
                arm.step_to(arm.target_position, close_gripper=True)
        for name in ("qpos", "qvel", "ctrl"):
            np.testing.assert_array_equal(
                getattr(sawyer.mj_data, name), getattr(as_is.mj_data, name)
            )
    finally:
        as_is.close()
