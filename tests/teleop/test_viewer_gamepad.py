"""``sapomdp teleop --input gamepad --view`` under Xvfb: the viewer window with a gamepad (an SDL
virtual controller attached in the same process, its stick held left) driving the Sawyer."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from tests.teleop.conftest import REPO, teleop_env

pytestmark = pytest.mark.slow

#: Attach a virtual controller, hold the left stick to the left (+y), run the CLI in-process.
SCRIPT = """
import sys
from tests.teleop.virtual_gamepad import VirtualGamepad
from sapomdp.commands.teleop import main
pad = VirtualGamepad()
pad.axis(0, -1.0)
sys.exit(main(sys.argv[1:]))
"""


def test_a_gamepad_drives_the_sawyer_in_the_viewer(xvfb: str, tmp_path: Path) -> None:
    out = tmp_path / "session"
    env = teleop_env(xvfb)
    env["PYTHONPATH"] = f"{REPO / 'src'}:{REPO}"
    args = ["--input", "gamepad", "--view", "--out", str(out), "--max-seconds", "20"]
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT, *args, "--set", "planner.kind=teleop"],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    help_line = next(line for line in done.stdout.splitlines() if "move +y" in line)
    assert help_line.startswith("left stick left ")  # the help names the gamepad's controls
    steps = [json.loads(line) for line in (out / "episode.jsonl").read_text().splitlines()]
    pushed = [s for s in steps if s.get("operator_velocity")]
    assert len(pushed) >= 10, steps[:3]
    assert pushed[-1]["operator_velocity"][1] == pytest.approx(0.1, rel=1e-3)
    assert pushed[-1]["operator_input"] == "+y"
    assert steps[-1]["ee_position"][1] - steps[0]["ee_position"][1] > 0.05  # it went left
