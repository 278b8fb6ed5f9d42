"""The ROS tutorial's example (docs/tutorials/ros.md), as a new user runs it, against a real
roscore: the node, then ``rostopic echo /sapomdp/belief`` and a two-second ``rostopic pub`` of
the tutorial's diagonal
Twist. The belief must concentrate on the lemon while the Twist is published, and the robot
must then finish the job alone: grasp the lemon with the (default) simulated Sawyer, lift it,
and start a new episode from the prior. Before the Twist, a newcomer reads the page for a
while: the node waits for the person (``arbitration.assist_from = "first_input"``, the
default of ``sapomdp ros``), so all that time the belief is exactly the page's prior."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest

from tests.processes import guarded
from tests.ros.conftest import NodeProcess, RosMaster

#: Needs a real roscore (scripts/install-system-deps.sh installs ros-core).
pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]

#: How long the newcomer reads before publishing, s (the node runs ~100 control steps).
READING_PACE_S = 10.0

#: The commands of the ROS tutorial, verbatim.
ECHO = "rostopic echo /sapomdp/belief"
PUBLISH = "timeout 2 rostopic pub -r 10 /cmd_vel geometry_msgs/Twist '{linear: {x: 0.1, y: 0.1}}'"


def test_the_tutorials_commands_are_the_ones_tested() -> None:
    section = (REPO / "docs" / "tutorials" / "ros.md").read_text(encoding="utf-8")
    assert "sapomdp ros --true-goal lemon" in section
    assert ECHO in section and PUBLISH in section


def _beliefs(text: str) -> list[list[float]]:
    """The ``data: [...]`` of every message ``rostopic echo`` printed."""
    return [
        [float(v) for v in m.group(1).split(",")]
        for m in re.finditer(r"^data: \[([^\]]*)\]", text, re.M)
    ]


def test_a_diagonal_twist_concentrates_the_belief_on_the_lemon_and_it_is_grasped(
    ros_master: RosMaster, tmp_path: Path
) -> None:
    node = NodeProcess(ros_master, tmp_path / "node.log", "--true-goal", "lemon")
    echo_log = (tmp_path / "echo.log").open("wb")
    echo = subprocess.Popen(
        guarded("bash", "-c", ECHO),
        env=ros_master.env,
        stdout=echo_log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 60
        while not _beliefs((tmp_path / "echo.log").read_text()):
            assert node.alive() and echo.poll() is None, node.text()
            assert time.monotonic() < deadline, "no belief on /sapomdp/belief"
            time.sleep(0.2)
        time.sleep(READING_PACE_S)  # the newcomer reads on; nothing is published
        waiting = _beliefs((tmp_path / "echo.log").read_text())
        assert len(waiting) > 1 and all(
            b == pytest.approx([0.6, 0.2, 0.2], abs=1e-12) for b in waiting
        ), waiting  # silent: exactly the prior, every step
        assert "grasped" not in node.text(), node.text()  # the robot waited for the person
        published = subprocess.run(
            ["bash", "-c", PUBLISH], env=ros_master.env, capture_output=True, timeout=30
        )
        assert published.returncode == 124, published  # stopped by timeout after 2 s
        deadline = time.monotonic() + 30
        while "grasped lemon, lifted" not in node.text():  # the Sawyer, by default
            assert node.alive(), node.text()
            assert time.monotonic() < deadline, node.text()
            time.sleep(0.2)
        # ... then the new episode starts from the prior again (after the Sawyer's reset)
        deadline = time.monotonic() + 30
        while _beliefs((tmp_path / "echo.log").read_text())[-1][2] > 0.5:
            assert time.monotonic() < deadline, "no new episode after the grasp"
            time.sleep(0.2)
        beliefs = _beliefs((tmp_path / "echo.log").read_text())
        lemon = [b[2] for b in beliefs]
        assert max(lemon) > 0.99, lemon  # concentrated on the lemon
        assert beliefs[-1] == pytest.approx([0.6, 0.2, 0.2], abs=0.01)
        assert "new episode" in node.text()
        assert node.interrupt() == 0, node.text()
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(echo.pid, signal.SIGTERM)
        echo.wait(timeout=10)
        echo_log.close()
        node.kill()
