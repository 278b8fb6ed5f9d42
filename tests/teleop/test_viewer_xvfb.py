"""``sapomdp teleop`` in the MuJoCo viewer under Xvfb, driven by xdotool key presses.

The test paces itself by the session's own record, not by the wall clock: each key press is
followed by a wait until ``episode.jsonl`` shows the press's ``HOLD_STEPS`` control steps, so
the arm gets the same number of steered steps on an idle machine and beside other work (a
loaded machine runs fewer control steps per second; with presses every 0.25 s the arm had
moved 2.3 cm instead of > 5 cm).
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from tests.processes import die_with_parent, kill_group
from tests.teleop.conftest import teleop_env, viewer_window, xdotool

pytestmark = pytest.mark.slow

#: Control steps one press holds its direction (``--hold-steps``).
HOLD_STEPS = 3
#: Presses of +y and then of -z, with the assistance switched off (Keypad 0) so that only the
#: keys move the arm: 6 presses of +y are 18 steps of the operator's +y command, toward the
#: spoon (about 0.2 m along +y from the start, and lower). With the assistance on, the robot
#: also moves in the steps between presses, whose number depends on the machine's speed (a
#: loaded machine runs more control steps while the test reads the record): it then reached
#: the spoon and grasped it, ending the episode, in some runs and not in others.
Y_TAPS, Z_TAPS = 6, 2
#: Steps after a press with no sign of it before the key is pressed again (a press sent while
#: the window was still mapping its input can be lost; counted in steps, not seconds).
LOST_AFTER_STEPS = 30
#: Only ends a hang: a condition the session never reaches (not a speed requirement).
HANG_CEILING_S = 300.0


def _steps(path: Path) -> list[dict[str, Any]]:
    """The complete lines of ``episode.jsonl`` so far (the session flushes each step)."""
    if not path.exists():
        return []
    lines = path.read_text().splitlines(keepends=True)
    return [json.loads(line) for line in lines if line.endswith("\n")]


def _wait_for(app: subprocess.Popen[str], what: str, ready: Callable[[], bool]) -> None:
    """Poll until ``ready()``; fail if the session exits or never gets there."""
    ceiling = time.monotonic() + HANG_CEILING_S
    while not ready():
        assert app.poll() is None, f"teleop exited while waiting for {what}"
        assert time.monotonic() < ceiling, f"no {what} after {HANG_CEILING_S:.0f} s"
        time.sleep(0.05)


def _tap(display: str, app: subprocess.Popen[str], episode: Path, key: str, name: str) -> None:
    """Press ``key`` and wait until the session has applied ``name`` for ``HOLD_STEPS`` steps
    (pressing again if ``LOST_AFTER_STEPS`` steps pass without it)."""
    since = len(_steps(episode))
    xdotool(display, "key", key)

    def held() -> bool:
        nonlocal since
        steps = _steps(episode)
        assert not steps or steps[-1]["grasp"] is None, "a grasp ended the episode mid-presses"
        inputs = [s["operator_input"] for s in steps[since:]]
        if name not in inputs and len(inputs) >= LOST_AFTER_STEPS:
            since += len(inputs)
            xdotool(display, "key", key)  # the press was lost: press again
            return False
        return inputs.count(name) >= HOLD_STEPS

    _wait_for(app, f"{HOLD_STEPS} steps of {name}", held)


def test_viewer_keys_steer_the_arm_and_the_belief(xvfb: str, tmp_path: Path) -> None:
    out = tmp_path / "session"
    episode = out / "episode.jsonl"
    env = teleop_env(xvfb)
    app = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sapomdp.commands.teleop",
            "--out",
            str(out),
            "--hold-steps",
            str(HOLD_STEPS),
            "--max-seconds",
            str(2 * HANG_CEILING_S),  # a ceiling only: the test quits the session itself
        ],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=die_with_parent,
    )
    try:
        window = viewer_window(xvfb, app)
        xdotool(xvfb, "windowfocus", "--sync", window)
        _wait_for(app, "first control step", lambda: bool(_steps(episode)))
        xdotool(xvfb, "key", "KP_0")  # assistance off: the arm moves by the keys alone
        _wait_for(app, "assistance off", lambda: not _steps(episode)[-1]["assistance"])
        # Steer toward the spoon: +y (Keypad 4) and down (Keypad 3), then quit (Keypad -).
        for _ in range(Y_TAPS):
            _tap(xvfb, app, episode, "KP_4", "+y")
        for _ in range(Z_TAPS):
            _tap(xvfb, app, episode, "KP_3", "-z")
        xdotool(xvfb, "key", "KP_Subtract")
        _, stderr = app.communicate(timeout=HANG_CEILING_S)
    finally:
        if app.poll() is None:
            kill_group(app)
            app.communicate()
    assert app.returncode == 0, stderr
    steps = _steps(episode)
    inputs = [s["operator_input"] for s in steps]
    assert inputs.count("+y") >= Y_TAPS * HOLD_STEPS and inputs.count("-z") >= Z_TAPS * HOLD_STEPS
    assert not any(s["assistance"] for s in steps if s["operator_input"] != "none")
    start, end = steps[0]["ee_position"], steps[-1]["ee_position"]
    assert end[1] - start[1] > 0.05  # moved toward the robot's left, where the spoon is
    belief = steps[-1]["belief"]
    assert belief["spoon"] > 0.5 and belief["spoon"] > belief["bowl"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == len(steps)
