"""``sapomdp export-bag``: bags read back with rosbags (and Debian's ``rosbag info``)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from sapomdp.assembly import run_config
from sapomdp.cli import main
from sapomdp.config import load
from sapomdp.ros._rospy import load_ros
from sapomdp.ros.bag import BagFormat, export_bag, load_episode
from sapomdp.ros.bridge import TOPIC_TYPES, Topic, parse_belief_label, topic_name
from tests.ros.episode_fixture import write_fixture_run


def _read(path: Path) -> dict[str, list[tuple[int, object]]]:
    out: dict[str, list[tuple[int, object]]] = {}
    with AnyReader([path]) as reader:
        for conn, stamp, raw in reader.messages():
            out.setdefault(conn.topic, []).append((stamp, reader.deserialize(raw, conn.msgtype)))
    return out


@pytest.fixture
def real_run(tmp_path: Path) -> Path:
    """A real episode from the core's runner (hindsight planner, seconds)."""
    config = load(None, ["planner.kind=hindsight", "episode.max_steps=40"])
    run_config(config, tmp_path / "run")
    return tmp_path / "run"


def test_both_formats_round_trip(real_run: Path) -> None:
    episode = load_episode(real_run)
    records = [json.loads(line) for line in (real_run / "episode.jsonl").read_text().splitlines()]
    paths = export_bag(real_run, BagFormat.BOTH, start_time_s=1_700_000_000.0)
    assert paths[BagFormat.ROS1].suffix == ".bag" and paths[BagFormat.MCAP].is_dir()
    assert list(paths[BagFormat.MCAP].glob("*.mcap"))
    for fmt, path in paths.items():
        topics = _read(path)
        assert set(topics) == {topic_name(t) for t in Topic}, fmt
        beliefs = topics[topic_name(Topic.BELIEF)]
        assert len(beliefs) == len(records)
        for (stamp, msg), rec in zip(beliefs, records, strict=True):
            assert stamp == round((1_700_000_000.0 + rec["time_s"]) * 1e9)
            names = parse_belief_label(msg.layout.dim[0].label)  # type: ignore[attr-defined]
            assert names == episode.object_names
            assert np.allclose(msg.data, [rec["belief"][n] for n in names])  # type: ignore[attr-defined]
        _, markers = topics[topic_name(Topic.MARKERS)][-1]
        spheres = [m for m in markers.markers if m.ns == "objects"]  # type: ignore[attr-defined]
        assert len(spheres) == len(episode.object_names)
        assert spheres[0].header.frame_id == "sapomdp_workspace"
        _, twist = topics[topic_name(Topic.COMMAND)][0]
        assert np.isclose(twist.linear.x, records[0]["command"][0] / episode.dt)  # type: ignore[attr-defined]


def test_ros1_bag_matches_debian_rosbag_and_message_md5s(tmp_path: Path) -> None:
    run = write_fixture_run(tmp_path / "run")
    bag = export_bag(run, BagFormat.ROS1)[BagFormat.ROS1]
    info = subprocess.run(
        ["rosbag", "info", "--yaml", str(bag)], capture_output=True, text=True, check=True
    )
    assert "messages: 160" in info.stdout  # 20 steps × 8 topics
    ros = load_ros()
    debian = {
        "std_msgs/Float64MultiArray": ros.std_msgs.Float64MultiArray,
        "std_msgs/Float64": ros.std_msgs.Float64,
        "std_msgs/String": ros.std_msgs.String,
        "geometry_msgs/PointStamped": ros.geometry_msgs.PointStamped,
        "geometry_msgs/PoseStamped": ros.geometry_msgs.PoseStamped,
        "geometry_msgs/Twist": ros.geometry_msgs.Twist,
        "visualization_msgs/MarkerArray": ros.visualization_msgs.MarkerArray,
    }
    with AnyReader([bag]) as reader:
        for conn in reader.connections:
            ros1_type = TOPIC_TYPES[Topic(conn.topic.rsplit("/", 1)[1])]
            assert conn.digest == debian[ros1_type]._md5sum, conn.topic


def _cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str]:
    code = main(["export-bag", *argv])
    return code, capsys.readouterr().err


def test_malformed_run_dirs_exit_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err = _cli(capsys, str(tmp_path / "missing"))
    assert code == 2 and err.count("\n") == 1 and "not a directory" in err

    run = write_fixture_run(tmp_path / "run")
    (run / "summary.json").unlink()
    code, err = _cli(capsys, str(run))
    assert code == 2 and err.count("\n") == 1 and "summary.json is missing" in err

    run = write_fixture_run(tmp_path / "run2")
    with (run / "episode.jsonl").open("a") as f:
        f.write("{not json\n")
    code, err = _cli(capsys, str(run))
    assert code == 2 and err.count("\n") == 1 and "episode.jsonl:21: not JSON" in err

    run = write_fixture_run(tmp_path / "run3")
    lines = (run / "episode.jsonl").read_text().splitlines()
    bad = json.loads(lines[3])
    bad["belief"] = {"bowl": 1.0}
    lines[3] = json.dumps(bad)
    (run / "episode.jsonl").write_text("\n".join(lines) + "\n")
    code, err = _cli(capsys, str(run), "--format", "mcap")
    assert code == 2 and err.count("\n") == 1 and "episode.jsonl:4" in err


def test_cli_writes_and_refuses_to_overwrite(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = write_fixture_run(tmp_path / "run")
    out = tmp_path / "ep.bag"
    assert main(["export-bag", str(run), "--out", str(out)]) == 0
    assert out.is_file() and str(out) in capsys.readouterr().out
    code, err = _cli(capsys, str(run), "--out", str(out))
    assert code == 2 and "exists" in err
