"""``launch/sapomdp.launch`` really starts the node under roslaunch with its defaults (teleop and
RViz are optional and off by default: neither is installable here, and roslaunch must print no
red "cannot launch node" line for them), and the RViz config is valid YAML (read with
ruamel.yaml, which rosbags brings) pointing at the node's topics."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from ruamel.yaml import YAML

from tests.processes import guarded
from tests.ros.conftest import REPO, RosMaster, run_probe

#: Needs a real roscore (scripts/install-system-deps.sh installs ros-core).
pytestmark = pytest.mark.slow

LAUNCH_DIR = REPO / "launch"


def test_roslaunch_starts_the_node(ros_master: RosMaster, tmp_path: Path) -> None:
    env = {
        **ros_master.env,
        "ROS_PACKAGE_PATH": str(LAUNCH_DIR),
        "SAPOMDP_PYTHON": sys.executable,
    }
    log = (tmp_path / "roslaunch.log").open("wb")
    launch = subprocess.Popen(
        guarded(  # roslaunch's nodes die with pytest too
            "roslaunch",
            str(LAUNCH_DIR / "sapomdp.launch"),
            "true_goal:=lemon",
            "set:=planner.kind=hindsight; episode.seed=3",
        ),
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    try:
        done = run_probe(ros_master, "--target", "0.70,0.16,0.88", "--goal", "lemon")
        result = json.loads(done.stdout.strip().splitlines()[-1])
        assert done.returncode == 0, (result, (tmp_path / "roslaunch.log").read_text())
        assert result["ce"] is not None  # ~true_goal reached the node as a param
        launch.send_signal(signal.SIGINT)
        assert launch.wait(timeout=120) == 0
        text = (tmp_path / "roslaunch.log").read_text(errors="replace")
        assert "ERROR" not in text and "cannot launch node" not in text, text
    finally:
        if launch.poll() is None:
            os.killpg(launch.pid, signal.SIGKILL)
            launch.wait(timeout=5)
        log.close()


def test_rviz_config_shows_the_node_topics() -> None:
    config = YAML(typ="safe").load((LAUNCH_DIR / "sapomdp.rviz").read_text())
    manager = config["Visualization Manager"]
    assert manager["Global Options"]["Fixed Frame"] == "sapomdp_workspace"
    topics = {d.get("Marker Topic") or d.get("Topic") for d in manager["Displays"]}
    assert {"/sapomdp/markers", "/sapomdp/ee_pose", "/sapomdp/goal"} <= topics
