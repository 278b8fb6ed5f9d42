"""The teleop session's grasp: the key requests it, the status line says what happened, and
keys after the grasp are answered (kinematic arm; the viewer and terminal only report keys)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sapomdp.assembly import make_arm
from sapomdp.config import load
from sapomdp.teleop.keymap import TERMINAL_KEYMAP, VIEWER_KEYMAP, Action, terminal_keymap
from sapomdp.teleop.session import TeleopSession
from sapomdp.teleop.status import REFUSAL_SHOWN_S, session_status

OVER_LEMON = "scene.ee_start=[0.7, 0.16, 0.88]"


def _session(tmp_path: Path, *overrides: str) -> TeleopSession:
    config = load(None, ['episode.backend="kinematic"', 'planner.kind="teleop"', *overrides])
    return TeleopSession(config, make_arm(config), tmp_path)


def test_the_grasp_key_grasps_the_object_under_the_gripper(tmp_path: Path) -> None:
    session = _session(tmp_path, OVER_LEMON)
    session.handle(Action.GRASP)
    record = session.step()
    assert record is not None and record.grasp == "lemon" and record.operator_input == "grasp"
    assert session.step() is None  # the grasp is over (symbolic on the kinematic arm)
    assert session.outcome is not None and session.outcome.object_name == "lemon"
    status = session_status(session, TERMINAL_KEYMAP)
    assert status.event.startswith("grasped the lemon - x: new episode, q: quit")
    session.handle(Action.MOVE_POS_X)
    assert "1 keys ignored" in session_status(session, TERMINAL_KEYMAP).event
    session.handle(Action.RESET)
    assert session.outcome is None and session.step() is not None
    summary = session.close()
    assert summary["episodes"][0]["grasped"] == "lemon"


def test_a_grasp_request_out_of_reach_is_ignored_and_the_status_says_so(tmp_path: Path) -> None:
    session = _session(tmp_path)
    start = session.ee_position()
    session.handle(Action.GRASP)
    record = session.step()
    assert record is not None and record.grasp is None and record.grasp_ignored
    np.testing.assert_array_equal(session.ee_position(), start)
    event = session_status(session, VIEWER_KEYMAP).event
    assert event == "grasp ignored: no object within reach - steer closer, then Keypad Enter"
    session.close()


def test_the_grasp_ignored_line_stays_long_enough_to_read(tmp_path: Path) -> None:
    """2 s of control steps (20 at Δt = 0.1 s; teleop paces them in real time): the line does
    not vanish with the next step, and then gives way to the usual status."""
    session = _session(tmp_path, 'planner.kind="pomcp"')
    session.handle(Action.GRASP)
    events = []
    for _ in range(round(REFUSAL_SHOWN_S / session.model.dt) + 3):
        session.step()
        events.append(session_status(session, TERMINAL_KEYMAP).event)
    shown = round(REFUSAL_SHOWN_S / session.model.dt)
    assert REFUSAL_SHOWN_S >= 1.5
    assert all(e.startswith("grasp ignored: no object within reach") for e in events[:shown])
    assert not any(e.startswith("grasp ignored") for e in events[shown:]), events[shown:]
    session.close()


def test_the_status_says_when_the_robot_waits_for_the_first_input(tmp_path: Path) -> None:
    session = _session(tmp_path, 'planner.kind="pomcp"', 'arbitration.assist_from="first_input"')
    start = session.ee_position()
    for _ in range(3):
        session.step()
    np.testing.assert_array_equal(session.ee_position(), start)
    event = session_status(session, TERMINAL_KEYMAP).event
    assert event == "the robot waits for your first input - press a move key to steer"
    session.handle(Action.MOVE_POS_X)
    session.step()
    assert session_status(session, TERMINAL_KEYMAP).event.startswith("moving; most likely goal")
    session.close()


def test_the_terminal_keys_come_from_the_config() -> None:
    config = load(None, ['teleop.terminal_keys={grasp="e", quit="z"}'])
    keymap = terminal_keymap(config.teleop.terminal_keys)
    assert keymap.action_for("e") is Action.GRASP and keymap.action_for("z") is Action.QUIT
    assert keymap.action_for("g") is None and keymap.action_for("w") is Action.MOVE_POS_X
