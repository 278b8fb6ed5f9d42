"""``sapomdp ros`` against a real roscore: belief follows Twists, markers arrive, malformed
Twists are dropped, the node survives a master restart, SIGINT stops it cleanly."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.processes import HANG_CEILING_S, die_with_parent, wait_until
from tests.ros.conftest import NodeProcess, RosMaster, run_probe

#: Needs a real roscore (scripts/install-system-deps.sh installs ros-core).
pytestmark = pytest.mark.slow

# The lemon's goal point: object position + 5 cm hover height (configs/paper.toml).
LEMON_TARGET = "0.70,0.16,0.88"
NODE_ARGS = ("--true-goal", "lemon", "--set", "planner.kind=hindsight")


def _probe(master: RosMaster, *extra: str) -> dict[str, object]:
    done = run_probe(master, "--target", LEMON_TARGET, "--goal", "lemon", *extra)
    assert done.stdout.strip(), done.stderr
    result: dict[str, object] = json.loads(done.stdout.strip().splitlines()[-1])
    assert done.returncode == 0, result
    return result


def test_belief_moves_to_lemon_and_markers_arrive(ros_master: RosMaster, tmp_path: Path) -> None:
    node = NodeProcess(ros_master, tmp_path / "node.log", *NODE_ARGS)
    try:
        result = _probe(ros_master)
        assert result["p"] >= 0.9
        assert result["label"] == "bowl,spoon,lemon"
        assert isinstance(result["ce"], float) and result["ce"] < 0.16  # -log2(0.9) = 0.152
        markers = result["markers"]
        assert isinstance(markers, list)
        objects = {m["id"]: m for m in markers if m["ns"] == "objects"}
        assert sorted(objects) == [0, 1, 2]
        assert objects[2]["scale"] > max(objects[0]["scale"], objects[1]["scale"])
        assert any(m["ns"] == "labels" and m["text"].startswith("lemon") for m in markers)
        assert node.alive(), node.text()
        assert node.interrupt() == 0, node.text()
        assert "SIGINT received" in node.text()
    finally:
        node.kill()


def test_a_grasp_request_on_the_grasp_topic_grasps_the_lemon(
    ros_master: RosMaster, tmp_path: Path
) -> None:
    # Direct teleop: only the operator's request can grasp.
    node = NodeProcess(
        ros_master, tmp_path / "node.log", "--true-goal", "lemon", "--set", "planner.kind=teleop"
    )
    try:
        result = _probe(ros_master, "--grasp")
        assert "grasp" in result["inputs"]
        wait_until(lambda: "grasped lemon" in node.text(), "grasp", node.alive)
        assert "grasped lemon" in node.text() and "new episode" in node.text(), node.text()
        assert node.interrupt() == 0, node.text()
    finally:
        node.kill()


def test_malformed_twists_are_dropped(ros_master: RosMaster, tmp_path: Path) -> None:
    node = NodeProcess(ros_master, tmp_path / "node.log", *NODE_ARGS)
    try:
        result = _probe(ros_master, "--malformed")
        assert result["malformed"] > 0
        assert node.alive(), node.text()
        assert "dropped a malformed Twist" in node.text()
    finally:
        node.kill()


def test_node_recovers_after_master_restart(ros_master: RosMaster, tmp_path: Path) -> None:
    node = NodeProcess(ros_master, tmp_path / "node.log", *NODE_ARGS, "_master_check_period:=0.5")
    try:
        _probe(ros_master, "--threshold", "0.0")  # the node is up and publishing
        ros_master.stop()
        # The node notices (its watchdog) and keeps running without a master.
        wait_until(lambda: "unreachable" in node.text(), "master unreachable", node.alive)
        assert node.alive(), node.text()
        ros_master.start()
        # A fresh client only finds the node's topics (and the node its /cmd_vel publisher)
        # if the node registered again with the new master.
        try:
            result = _probe(ros_master)
        except AssertionError as exc:
            raise AssertionError(f"{exc}\n--- node log ---\n{node.text()}") from None
        assert result["p"] >= 0.9
        assert "registered" in node.text() and "again" in node.text()
        assert node.interrupt() == 0, node.text()
    finally:
        node.kill()


def test_external_mode_commands_an_arm_over_topics(ros_master: RosMaster, tmp_path: Path) -> None:
    # The probe plays both the operator and the arm (integrates ~cmd_vel, publishes the pose);
    # the node runs the default POMCP planner.
    node = NodeProcess(
        ros_master, tmp_path / "node.log", "--mode", "external", "--true-goal", "lemon"
    )
    try:
        result = _probe(ros_master, "--arm", "0.5,0.0,1.0")
        assert result["p"] >= 0.9
        assert isinstance(result["arm_commands"], int) and result["arm_commands"] >= 5
        ee = result["ee"]  # the node's ~ee_pose, i.e. the pose the fake arm reported
        assert isinstance(ee, list)
        lemon = (0.70, 0.16, 0.88)
        assert math.dist(ee, lemon) < math.dist((0.5, 0.0, 1.0), lemon) - 0.03
        assert node.interrupt() == 0, node.text()
    finally:
        node.kill()


def test_external_mode_goals_follow_the_object_topic(ros_master: RosMaster, tmp_path: Path) -> None:
    # A perception stand-in publishes the objects (MarkerArray, names in the markers' text);
    # a cup appears, later the lemon vanishes. The node logs each goal-set change with the
    # step it took effect and the step after which the object message arrived.
    node = NodeProcess(ros_master, tmp_path / "node.log", "--mode", "external")
    try:
        done = subprocess.run(
            [sys.executable, str(Path(__file__).with_name("object_probe.py"))],
            env=ros_master.env,
            capture_output=True,
            text=True,
            timeout=HANG_CEILING_S,
            check=False,
            start_new_session=True,
            preexec_fn=die_with_parent,
        )
        assert done.stdout.strip(), done.stderr
        result = json.loads(done.stdout.strip().splitlines()[-1])
        assert done.returncode == 0 and result["done"], result
        labels = [b["label"] for b in result["beliefs"]]
        assert "bowl,spoon,lemon,cup" in labels and labels[-1] == "bowl,spoon,cup"
        for belief in result["beliefs"]:  # the belief sums to one throughout
            assert belief["sum"] == pytest.approx(1.0, abs=1e-9), belief
        assert node.interrupt() == 0, node.text()
        changes = re.findall(
            r"goals now ([\w, ]+) at step (\d+) \(the object set on the topic changed after "
            r"step (\d+)\)",
            node.text(),
        )
        assert [c[0] for c in changes] == ["bowl, spoon, lemon, cup", "bowl, spoon, cup"]
        for _, step, arrived_after in changes:
            # read once per control step: a goal in the step the message arrived in, or the next
            assert 1 <= int(step) - int(arrived_after) <= 2, changes
    finally:
        node.kill()
