"""The SpaceMouse layer above ``pyspacemouse.read()``, fed with SpaceNavigator state tuples (no
SpaceMouse exists here). ``data/spacemouse_to_lemon.jsonl`` is a synthetic trace in
pyspacemouse's format — ``[t, x, y, z, roll, pitch, yaw, [buttons]]`` at the 10 Hz the session
polls — of a hand pushing the cap toward the lemon for 1.5 s (with tremor) and then resting."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from tests.teleop.conftest import run_sapomdp

from sapomdp.assembly import make_arm
from sapomdp.config import SpaceMouseConfig, load
from sapomdp.teleop.keymap import Action
from sapomdp.teleop.session import TeleopSession
from sapomdp.teleop.spacemouse import SpaceMouse, SpaceMouseState, spacemouse_velocity

TRACE = Path(__file__).with_name("data") / "spacemouse_to_lemon.jsonl"


def _reader(states: list[list[Any]]) -> Callable[[], Any]:
    """``read()`` returning the states in turn (the last one again once they run out)."""
    it: Iterator[list[Any]] = iter(states)
    last = states[-1]

    def read() -> Any:
        nonlocal last
        last = next(it, last)
        return tuple(last)

    return read


def _state(
    x: float = 0.0, y: float = 0.0, z: float = 0.0, buttons: tuple[int, ...] = (0, 0)
) -> list[Any]:
    return [0.0, x, y, z, 0.0, 0.0, 0.0, list(buttons)]


def test_the_cap_s_axes_map_to_the_workspace() -> None:
    config = SpaceMouseConfig()
    forward = SpaceMouseState(*_state(y=1.0))
    assert spacemouse_velocity(forward, config) == (0.1, 0.0, 0.0)  # forward: +x
    left = SpaceMouseState(*_state(x=-1.0))
    assert spacemouse_velocity(left, config) == (0.0, 0.1, 0.0)  # left: +y
    down = SpaceMouseState(*_state(z=-0.55))
    vz = spacemouse_velocity(down, config)[2]
    assert vz == pytest.approx(-0.1 * (0.55 - 0.1) / 0.9)
    assert spacemouse_velocity(SpaceMouseState(*_state(0.05, -0.05, 0.09)), config) == (
        0.0,
        0.0,
        0.0,
    )  # inside the deadband


def test_buttons_are_pressed_on_their_down_edge() -> None:
    states = [_state(), _state(buttons=(1, 0)), _state(buttons=(1, 0)), _state(buttons=(1, 1))]
    mouse = SpaceMouse(SpaceMouseConfig(), read=_reader(states))
    frames = [mouse.poll().actions for _ in states]
    assert frames == [(), (Action.GRASP,), (), (Action.TOGGLE_ASSISTANCE,)]


def test_a_recorded_push_toward_the_lemon_gets_it_grasped(tmp_path: Path) -> None:
    states = [json.loads(line) for line in TRACE.read_text().splitlines()]
    config = load(None, ['episode.backend="kinematic"'])
    mouse = SpaceMouse(config.teleop.spacemouse, read=_reader(states))
    session = TeleopSession(config, make_arm(config), tmp_path / "recorded")
    for _ in states:
        session.apply(mouse.poll())
        session.step()
        if session.outcome is not None:
            break
    session.close()
    # the operator only pushed; the assisting planner recognised the lemon and grasped it
    assert session.outcome is not None and session.outcome.object_name == "lemon"
    steps = [json.loads(line) for line in (tmp_path / "recorded" / "episode.jsonl").open()]
    pushed = [s for s in steps if s.get("operator_velocity") and any(s["operator_velocity"])]
    assert len(pushed) == 15
    assert pushed[-1]["belief"]["lemon"] > 0.9
    first = np.array(pushed[0]["operator_velocity"])
    assert first[0] > 0 and first[1] > 0 and first[2] < 0  # toward the lemon: +x, +y, down


def test_no_spacemouse_is_one_line_and_exit_2(tmp_path: Path) -> None:
    done = run_sapomdp(
        "teleop", "--input", "spacemouse", "--backend", "kinematic", "--out", str(tmp_path / "s")
    )
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sapomdp teleop: error: no SpaceMouse"), lines
