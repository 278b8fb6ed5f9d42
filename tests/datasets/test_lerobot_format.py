"""LeRobot v2.1 export, read back with pyarrow and checked against the layout LeRobot
documents (meta/info.json, episodes.jsonl, episodes_stats.jsonl, tasks.jsonl, one parquet
file and one mp4 per episode)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from sapomdp.autonomy.run_directory import read_steps
from sapomdp.datasets import DatasetFormat, export_dataset
from sapomdp.datasets.lerobot_format import VIDEO_KEY, video_frames
from sapomdp.errors import UserError

#: the keys LeRobot v2.1's info.json has
INFO_KEYS = {
    "codebase_version", "robot_type", "total_episodes", "total_frames", "total_tasks",
    "total_videos", "total_chunks", "chunks_size", "fps", "splits", "data_path", "video_path",
    "features",
}  # fmt: skip
LEROBOT_COLUMNS = {"timestamp", "frame_index", "episode_index", "index", "task_index"}


def _jsonl(path: Path) -> list[dict[str, object]]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def _check_layout(out: Path) -> dict[str, object]:
    info = json.loads((out / "meta/info.json").read_text())
    assert set(info) == INFO_KEYS and info["codebase_version"] == "v2.1"
    for i in range(info["total_episodes"]):
        table = pq.read_table(out / info["data_path"].format(episode_chunk=0, episode_index=i))
        columns = set(table.column_names)
        assert columns == {k for k, f in info["features"].items() if f["dtype"] != "video"}
        assert columns >= LEROBOT_COLUMNS
        for name, feature in info["features"].items():
            if feature["dtype"] == "video":
                continue
            values = np.asarray(table.column(name).to_pylist())
            shape = feature["shape"]
            assert values.shape[1:] == (tuple(shape) if shape != [1] else ())
    return info


def test_lerobot_layout_reads_back(demo_run: Path, teleop_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "lerobot"
    export_dataset([demo_run, teleop_run], DatasetFormat.LEROBOT, out)
    info = _check_layout(out)
    records = read_steps(demo_run)
    n = len(records)
    assert info["total_episodes"] == 3 and info["total_frames"] == n + 12 + 3
    assert info["fps"] == 10.0 and info["total_videos"] == 0 and VIDEO_KEY not in info["features"]
    episodes = _jsonl(out / "meta/episodes.jsonl")
    assert [e["length"] for e in episodes] == [n, 12, 3]
    assert _jsonl(out / "meta/tasks.jsonl")[0]["task_index"] == 0
    stats = _jsonl(out / "meta/episodes_stats.jsonl")
    assert stats[0]["stats"]["observation.state"]["count"] == [n]
    demo = pq.read_table(out / "data/chunk-000/episode_000000.parquet").to_pydict()
    np.testing.assert_allclose(demo["observation.state"], [r.ee_position for r in records], 1e-6)
    np.testing.assert_allclose(demo["action"][:-1], [r.command for r in records[1:]], atol=1e-7)
    goals = ["bowl", "spoon", "lemon"]
    assert [goals[i] for i in demo["intent"][:-1]] == [r.operator_goal for r in records[1:]]
    assert demo["next.done"][-1] and not any(demo["next.done"][:-1])
    assert demo["next.reward"][-2] == 10.0  # the grasp, chosen after the second-last frame
    assert demo["index"] == list(range(n)) and demo["timestamp"][1] == pytest.approx(0.1)
    teleop = pq.read_table(out / "data/chunk-000/episode_000002.parquet").to_pydict()
    assert teleop["index"] == list(range(n + 12, n + 15))


def test_a_non_empty_output_is_refused(demo_run: Path, tmp_path: Path) -> None:
    (tmp_path / "keep.txt").write_text("x")
    with pytest.raises(UserError, match="not empty"):
        export_dataset([demo_run], DatasetFormat.LEROBOT, tmp_path)


@pytest.mark.slow
def test_the_sawyer_demos_video_goes_with_its_frames(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from sapomdp.cli import main

    run = tmp_path / "sawyer"
    config = [
        "--config",
        "paper",
        "--backend",
        "robosuite",
        "--set",
        "operator.kind='rational'",
        "--quiet",
    ]
    assert main(["demo", *config, "--out", str(run)]) == 0
    out = tmp_path / "lerobot"
    assert main(["export-dataset", str(run), "--format", "lerobot", "--out", str(out)]) == 0
    assert ", 1 of 1 recorded videos -> " in capsys.readouterr().out
    info = _check_layout(out)
    video = out / info["video_path"].format(episode_chunk=0, video_key=VIDEO_KEY, episode_index=0)
    frames = video_frames(video)
    steps = len(read_steps(run))
    assert len(frames) == steps == info["total_frames"] and info["total_videos"] == 1
    assert info["features"][VIDEO_KEY]["shape"] == list(frames.shape[1:])
    stats = _jsonl(out / "meta/episodes_stats.jsonl")[0]["stats"][VIDEO_KEY]
    assert np.asarray(stats["mean"]).shape == (3, 1, 1)
