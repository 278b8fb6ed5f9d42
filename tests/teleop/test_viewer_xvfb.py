"""``sapomdp teleop`` in the MuJoCo viewer under Xvfb, driven by xdotool key presses."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest
from tests.processes import die_with_parent, kill_group
from tests.teleop.conftest import teleop_env, viewer_window, xdotool

pytestmark = pytest.mark.slow


def test_viewer_keys_steer_the_arm_and_the_belief(xvfb: str, tmp_path: Path) -> None:
    out = tmp_path / "session"
    env = teleop_env(xvfb)
    app = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sapomdp.commands.teleop",
            "--out",
            str(out),
            "--max-seconds",
            "90",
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
        time.sleep(1.0)
        # Steer toward the spoon: +y (Keypad 4) and down (Keypad 3), then quit (Keypad -).
        for _ in range(12):
            xdotool(xvfb, "key", "KP_4")
            time.sleep(0.25)
        for _ in range(4):
            xdotool(xvfb, "key", "KP_3")
            time.sleep(0.25)
        xdotool(xvfb, "key", "KP_Subtract")
        _, stderr = app.communicate(timeout=60)
    finally:
        if app.poll() is None:
            kill_group(app)
            app.communicate()
    assert app.returncode == 0, stderr
    steps = [json.loads(line) for line in (out / "episode.jsonl").read_text().splitlines()]
    pressed = [s for s in steps if s["operator_input"] != "none"]
    assert {s["operator_input"] for s in pressed} >= {"+y", "-z"}
    start, end = steps[0]["ee_position"], steps[-1]["ee_position"]
    assert end[1] - start[1] > 0.05  # moved toward the robot's left, where the spoon is
    belief = steps[-1]["belief"]
    assert belief["spoon"] > 0.5 and belief["spoon"] > belief["bowl"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == len(steps)
