"""The gamepad layer through SDL's real game-controller code, driven by an SDL virtual
controller (no gamepad exists here): stick, triggers and buttons to velocity and actions; a
session steered to the lemon and grasped with the A button, replayed from its inputs.jsonl by
the CLI to the same episode.jsonl byte for byte."""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from tests.teleop.conftest import run_sapomdp
from tests.teleop.virtual_gamepad import VirtualGamepad

from sapomdp.assembly import make_arm
from sapomdp.config import ControllerAxis, GamepadConfig, load
from sapomdp.teleop.gamepad import SDL_AXES, SDL_BUTTONS, Gamepad, gamepad_velocity
from sapomdp.teleop.keymap import Action
from sapomdp.teleop.session import TeleopSession

LEMON_GOAL = np.array([0.70, 0.16, 0.88])  # the lemon + 5 cm hover height, m
LEFTX, LEFTY = SDL_AXES[ControllerAxis.LEFTX], SDL_AXES[ControllerAxis.LEFTY]
LEFT_TRIGGER = SDL_AXES[ControllerAxis.LEFTTRIGGER]
RIGHT_TRIGGER = SDL_AXES[ControllerAxis.RIGHTTRIGGER]


@pytest.fixture
def pad() -> Iterator[VirtualGamepad]:
    virtual = VirtualGamepad()
    yield virtual
    virtual.detach()


def test_stick_and_triggers_give_the_velocity(pad: VirtualGamepad) -> None:
    gamepad = Gamepad(GamepadConfig())
    assert gamepad.poll().velocity_mps == (0.0, 0.0, 0.0)  # at rest
    pad.axis(LEFTY, -1.0)  # stick up: +x, full speed
    np.testing.assert_allclose(gamepad.poll().velocity_mps, (0.1, 0.0, 0.0), atol=1e-4)
    pad.axis(LEFTY, -math.sqrt(0.5))
    pad.axis(LEFTX, -math.sqrt(0.5))  # up and left: the +x+y diagonal
    vx, vy, _ = gamepad.poll().velocity_mps
    assert vx == pytest.approx(vy, rel=1e-3) and vx == pytest.approx(0.1 / math.sqrt(2), rel=1e-3)
    pad.axis(LEFTY, -0.1)
    pad.axis(LEFTX, 0.0)  # within the 0.15 deadband
    assert gamepad.poll().velocity_mps == (0.0, 0.0, 0.0)
    pad.trigger(RIGHT_TRIGGER, 1.0)
    np.testing.assert_allclose(gamepad.poll().velocity_mps, (0.0, 0.0, 0.1), atol=1e-4)
    pad.trigger(RIGHT_TRIGGER, 0.0)
    pad.trigger(LEFT_TRIGGER, 0.5)
    expected_z = -0.1 * (0.5 - 0.15) / 0.85
    np.testing.assert_allclose(gamepad.poll().velocity_mps, (0.0, 0.0, expected_z), atol=1e-4)


def test_buttons_give_actions_in_order(pad: VirtualGamepad) -> None:
    gamepad = Gamepad(GamepadConfig())
    config = GamepadConfig()
    for button in (config.button_grasp, config.button_assistance, config.button_reset):
        pad.press(SDL_BUTTONS[button])
    assert gamepad.poll().actions == (Action.GRASP, Action.TOGGLE_ASSISTANCE, Action.RESET)
    assert gamepad.poll().actions == ()  # each press once
    pad.press(SDL_BUTTONS[config.button_quit])
    assert gamepad.poll().actions == (Action.QUIT,)


def test_the_radial_deadband_keeps_a_diagonal_s_direction() -> None:
    config = GamepadConfig()
    axes = {ControllerAxis.LEFTY: -0.3, ControllerAxis.LEFTX: -0.3}  # radius 0.42
    vx, vy, vz = gamepad_velocity(axes, config)
    assert vx == pytest.approx(vy) and vz == 0.0
    assert math.hypot(vx, vy) == pytest.approx(0.1 * (math.hypot(0.3, 0.3) - 0.15) / 0.85)


def _steer_to_lemon(pad: VirtualGamepad, session: TeleopSession) -> None:
    """The operator's hand: the stick and triggers point from the gripper to the lemon."""
    to_lemon = LEMON_GOAL - session.ee_position()
    u = to_lemon / np.linalg.norm(to_lemon)
    pad.axis(LEFTY, -u[0])
    pad.axis(LEFTX, -u[1])
    pad.trigger(LEFT_TRIGGER, max(0.0, -u[2]))
    pad.trigger(RIGHT_TRIGGER, max(0.0, u[2]))


def test_a_gamepad_session_grasps_the_lemon_and_replays_byte_for_byte(
    pad: VirtualGamepad, tmp_path: Path
) -> None:
    config = load(None, ['episode.backend="kinematic"'])
    gamepad = Gamepad(config.teleop.gamepad)
    recorded = tmp_path / "recorded"
    session = TeleopSession(config, make_arm(config), recorded)
    for _ in range(200):
        last = session.last_record()
        if last is not None and last.reached == "lemon":
            pad.press(SDL_BUTTONS[config.teleop.gamepad.button_grasp])
        else:
            _steer_to_lemon(pad, session)
        session.apply(gamepad.poll())
        session.step()
        if session.outcome is not None:
            break
    summary = session.close()
    assert session.outcome is not None and session.outcome.object_name == "lemon"
    assert summary["episodes"][0]["grasped"] == "lemon"
    steps = [json.loads(line) for line in (recorded / "episode.jsonl").read_text().splitlines()]
    assert steps[-1]["operator_input"] == "grasp"
    assert steps[-2]["belief"]["lemon"] > 0.9
    assert all("operator_velocity" in s for s in steps[:-1])  # the grasp is the A button

    replayed = tmp_path / "replayed"
    done = run_sapomdp(
        "teleop", "--input", "replay", str(recorded / "inputs.jsonl"), "--out", str(replayed)
    )
    assert done.returncode == 0, done.stderr
    assert (replayed / "episode.jsonl").read_bytes() == (recorded / "episode.jsonl").read_bytes()


def test_no_gamepad_is_one_line_and_exit_2(tmp_path: Path) -> None:
    done = run_sapomdp(
        "teleop", "--input", "gamepad", "--backend", "kinematic", "--out", str(tmp_path / "s")
    )
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "sapomdp teleop: error: no gamepad found: SDL sees 0 joystick(s); connect one, "
        "or use --input terminal or viewer"
    ]
