"""The ROS tutorial's example (docs/tutorials/ros.md), as a new user runs it, against a real
roscore: the node, then ``rostopic echo /sapomdp/belief`` and the tutorial's ``rostopic pub`` of
a diagonal Twist. The belief must concentrate on the lemon while the Twist is published, and the
robot must then finish the job alone: grasp the lemon with the (default) simulated Sawyer, lift
it, and start a new episode from the prior. Before the Twist, a newcomer reads the tutorial for
a while: the node waits for the person (``arbitration.assist_from = "first_input"``, the default
of ``sapomdp ros``), so all that time the belief is exactly the tutorial's prior.

The test paces itself by what the node publishes, not by the wall clock: "reading" is a number
of the node's control steps; the tutorial's ``timeout 2`` (stop publishing once the belief has
concentrated, about 2 s on an idle machine) becomes "stop the publisher once ``rostopic echo``
shows the lemon above 0.99" (on a loaded machine ``rostopic pub`` may take most of 2 s to start;
a SIGTERM during its registration can deadlock rospy's shutdown, hence the tutorial's ``-k 1``).
Every wait ends only a hang
(:data:`tests.processes.HANG_CEILING_S`), and every child runs in its own process group under
``tests/group_guard.py``, killed with the test."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from tests.processes import guarded, kill_group, stop_group, wait_until
from tests.ros.conftest import NodeProcess, RosMaster

#: Needs a real roscore (scripts/install-system-deps.sh installs ros-core).
pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]

#: How long the newcomer reads before publishing, in the node's control steps (5 s at
#: ``dt`` = 0.1 s on an idle machine).
READING_STEPS = 50

#: The commands of the ROS tutorial, verbatim.
ECHO = "rostopic echo /sapomdp/belief"
PUBLISH = (
    "timeout -k 1 2 rostopic pub -r 10 /cmd_vel geometry_msgs/Twist '{linear: {x: 0.1, y: 0.1}}'"
)
#: The publisher as the test runs it: stopped once the belief has concentrated (see above).
PUBLISH_UNTIL_STOPPED = PUBLISH.removeprefix("timeout -k 1 2 ")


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
    echo_log = tmp_path / "echo.log"
    with echo_log.open("wb") as out:
        echo = subprocess.Popen(
            guarded("bash", "-c", ECHO),
            env=ros_master.env,
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )

    def beliefs() -> list[list[float]]:
        return _beliefs(echo_log.read_text())

    def running() -> bool:
        return node.alive() and echo.poll() is None

    publisher: subprocess.Popen[bytes] | None = None
    try:
        wait_until(lambda: bool(beliefs()), "belief on /sapomdp/belief", running)
        first = len(beliefs())
        # The newcomer reads on; nothing is published.
        wait_until(lambda: len(beliefs()) >= first + READING_STEPS, "reading steps", running)
        waiting = beliefs()
        assert all(b == pytest.approx([0.6, 0.2, 0.2], abs=1e-12) for b in waiting), (
            waiting
        )  # silent: exactly the prior, every step
        assert "grasped" not in node.text(), node.text()  # the robot waited for the person
        with (tmp_path / "pub.log").open("wb") as out:
            publisher = subprocess.Popen(
                guarded("bash", "-c", PUBLISH_UNTIL_STOPPED),
                env=ros_master.env,
                stdout=out,
                stderr=subprocess.STDOUT,
                start_new_session=True,
            )
        wait_until(
            lambda: max(b[2] for b in beliefs()) > 0.99,
            "belief concentrated on the lemon while publishing",
            lambda: running() and publisher is not None and publisher.poll() is None,
        )
        stop_group(publisher)  # what the tutorial's `timeout -k 1 2` does
        # The Sawyer, by default, takes the arm on to the lemon alone ...
        wait_until(lambda: "grasped lemon, lifted" in node.text(), "grasp", node.alive)
        # ... then the new episode starts from the prior again (after the Sawyer's reset)
        wait_until(lambda: beliefs()[-1][2] <= 0.5, "new episode after the grasp", running)
        final = beliefs()
        assert max(b[2] for b in final) > 0.99  # concentrated on the lemon
        assert final[-1] == pytest.approx([0.6, 0.2, 0.2], abs=0.01)
        assert "new episode" in node.text()
        assert node.interrupt() == 0, node.text()
    finally:
        if publisher is not None:
            stop_group(publisher)
        kill_group(echo)
        node.kill()
