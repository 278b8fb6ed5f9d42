"""LeRobot datasets, format ``v2.1`` (``LeRobotDataset`` codebase version v2.1), written with
pyarrow.

Layout (LeRobot's v2.1 conventions: one parquet file and one video per episode, chunks of
1000 episodes)::

    OUT/meta/info.json                 codebase_version, fps, totals, splits, path templates,
                                       features (dtype, shape, names; video info)
    OUT/meta/episodes.jsonl            {"episode_index", "tasks", "length"} per episode
    OUT/meta/episodes_stats.jsonl      {"episode_index", "stats": {feature: min/max/mean/std/
                                       count}} per episode
    OUT/meta/tasks.jsonl               {"task_index", "task"}
    OUT/data/chunk-000/episode_000000.parquet
    OUT/videos/chunk-000/observation.images.front/episode_000000.mp4   (runs with a video)

Row ``k`` of an episode is LeRobot's frame ``k``: the state *after* control step ``k + 1``
(frame ``k`` of ``episode.mp4``, which the demo renders after every step) and the action the
robot took *next* (the last frame's action is zero, ``next.done`` true). Features:
``observation.state`` (end effector, m, workspace frame), ``observation.belief``,
``observation.operator_input``, ``observation.environment_state`` (goal points, m),
``action`` (the assisted displacement, m), ``action.robot`` (SAPOMDP action index),
``intent`` (the operator's goal index), ``next.reward``, ``next.done``, plus LeRobot's
``timestamp``, ``frame_index``, ``episode_index``, ``index``, ``task_index``.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sapomdp.autonomy.config import ArmKind
from sapomdp.datasets.episodes import DatasetEpisode
from sapomdp.errors import UserError

CODEBASE_VERSION = "v2.1"
CHUNKS_SIZE = 1000
DATA_PATH = "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet"
VIDEO_PATH = "videos/chunk-{episode_chunk:03d}/{video_key}/episode_{episode_index:06d}.mp4"
VIDEO_KEY = "observation.images.front"
#: ``robot_type`` by arm
ROBOT_TYPES = {ArmKind.ROBOSUITE: "sawyer", ArmKind.KINEMATIC: "kinematic_point_arm"}
TASK = "assist the operator in grasping the object they intend (a hidden goal)"


def _feature(dtype: str, names: Sequence[str] | None, shape: int = 1) -> dict[str, Any]:
    return {"dtype": dtype, "shape": [shape], "names": None if names is None else list(names)}


def features(episode: DatasetEpisode) -> dict[str, dict[str, Any]]:
    """``info.json``'s ``features`` (without the video, see :func:`_video_feature`)."""
    objects = episode.object_names
    goal_names = [f"{name}.{axis}" for name in objects for axis in "xyz"]
    return {
        "observation.state": _feature("float32", ["x", "y", "z"], 3),
        "observation.belief": _feature("float32", objects, len(objects)),
        "observation.operator_input": _feature("int64", None),
        "observation.environment_state": _feature("float32", goal_names, 3 * len(objects)),
        "action": _feature("float32", ["dx", "dy", "dz"], 3),
        "action.robot": _feature("int64", None),
        "intent": _feature("int64", None),
        "next.reward": _feature("float32", None),
        "next.done": _feature("bool", None),
        "timestamp": _feature("float32", None),
        "frame_index": _feature("int64", None),
        "episode_index": _feature("int64", None),
        "index": _feature("int64", None),
        "task_index": _feature("int64", None),
    }


def video_frames(path: Path) -> NDArray[np.uint8]:
    """Every frame of an MP4 (T×H×W×3 uint8), decoded with imageio's ffmpeg plugin."""
    import imageio.v3 as iio

    return np.stack(list(iio.imiter(path, plugin="FFMPEG")))


def _video_feature(frames: NDArray[np.uint8], fps: float) -> dict[str, Any]:
    _, height, width, channels = frames.shape
    return {
        "dtype": "video",
        "shape": [height, width, channels],
        "names": ["height", "width", "channels"],
        "info": {
            "video.fps": fps,
            "video.height": height,
            "video.width": width,
            "video.channels": channels,
            "video.codec": "h264",
            "video.pix_fmt": "yuv420p",
            "video.is_depth_map": False,
            "has_audio": False,
        },
    }


def episode_columns(episode: DatasetEpisode, offset: int, index: int) -> dict[str, np.ndarray]:
    """The parquet columns of one episode (``offset``: global index of its first frame)."""
    n = episode.steps
    after = slice(1, n + 1)  # the observation after each step
    next_command = np.vstack([episode.command[1:], np.zeros((1, 3))])
    next_robot = np.concatenate([episode.robot_action[1:], [0]])
    reward = episode.reward
    done = np.zeros(n, dtype=bool)
    done[-1] = True
    return {
        "observation.state": episode.ee_position[after].astype(np.float32),
        "observation.belief": episode.belief[after].astype(np.float32),
        "observation.operator_input": episode.operator_input[after],
        "observation.environment_state": np.repeat(
            episode.goal_positions.reshape(1, -1).astype(np.float32), n, axis=0
        ),
        "action": next_command.astype(np.float32),
        "action.robot": next_robot.astype(np.int64),
        "intent": episode.intent[1:],
        "next.reward": np.concatenate([reward[1:], [0.0]]).astype(np.float32),
        "next.done": done,
        "timestamp": (np.arange(n) / _fps(episode)).astype(np.float32),
        "frame_index": np.arange(n, dtype=np.int64),
        "episode_index": np.full(n, index, dtype=np.int64),
        "index": np.arange(offset, offset + n, dtype=np.int64),
        "task_index": np.zeros(n, dtype=np.int64),
    }


def _fps(episode: DatasetEpisode) -> float:
    return 1.0 / episode.config.model.dt


def _table(columns: dict[str, np.ndarray]) -> Any:
    import pyarrow as pa

    arrays = {}
    for name, values in columns.items():
        if values.ndim == 2:
            flat = pa.array(values.reshape(-1))
            arrays[name] = pa.FixedSizeListArray.from_arrays(flat, values.shape[1])
        else:
            arrays[name] = pa.array(values)
    return pa.table(arrays)


def _stats(values: np.ndarray) -> dict[str, list[float]]:
    v = values.astype(np.float64).reshape(len(values), -1)
    return {
        "min": v.min(axis=0).tolist(),
        "max": v.max(axis=0).tolist(),
        "mean": v.mean(axis=0).tolist(),
        "std": v.std(axis=0).tolist(),
        "count": [len(v)],
    }


def _image_stats(frames: NDArray[np.uint8]) -> dict[str, list[Any]]:
    """Per-channel stats of frames scaled to [0, 1], shaped (3, 1, 1) as LeRobot keeps them."""
    v = frames.astype(np.float64).reshape(-1, frames.shape[-1]) / 255.0

    def per_channel(x: np.ndarray) -> list[Any]:
        return [[[float(c)]] for c in x]

    return {
        "min": per_channel(v.min(axis=0)),
        "max": per_channel(v.max(axis=0)),
        "mean": per_channel(v.mean(axis=0)),
        "std": per_channel(v.std(axis=0)),
        "count": [len(frames)],
    }


def _write_jsonl(path: Path, rows: Sequence[dict[str, Any]]) -> None:
    path.write_text("".join(json.dumps(r) + "\n" for r in rows), encoding="utf-8")


def write_lerobot(episodes: Sequence[DatasetEpisode], out: Path) -> Path:
    """Write ``episodes`` as a LeRobot v2.1 dataset in ``out``; returns ``out``.

    Videos are kept only if every episode has one (LeRobot's features are per dataset) and
    its frame count equals the episode's steps.

    Raises:
        UserError: ``out`` is not empty, or the runs' control rates differ.
    """
    import pyarrow.parquet as pq

    if out.exists() and any(out.iterdir()):
        raise UserError(f"--out {out} is not empty")
    fps_values = {_fps(e) for e in episodes}
    if len(fps_values) > 1:
        raise UserError(f"runs with different control rates ({sorted(fps_values)} Hz)")
    fps = fps_values.pop()
    frames = [video_frames(e.video) if e.video is not None else None for e in episodes]
    with_video = all(
        f is not None and len(f) == e.steps for f, e in zip(frames, episodes, strict=True)
    )
    info_features = features(episodes[0])
    if with_video:
        first_frames = frames[0]
        assert first_frames is not None
        info_features[VIDEO_KEY] = _video_feature(first_frames, fps)
    (out / "meta").mkdir(parents=True, exist_ok=True)
    offset, episode_rows, stats_rows = 0, [], []
    for i, episode in enumerate(episodes):
        chunk = i // CHUNKS_SIZE
        columns = episode_columns(episode, offset, i)
        path = out / DATA_PATH.format(episode_chunk=chunk, episode_index=i)
        path.parent.mkdir(parents=True, exist_ok=True)
        pq.write_table(_table(columns), path)
        stats = {name: _stats(values) for name, values in columns.items()}
        episode_frames = frames[i]
        if with_video and episode_frames is not None and episode.video is not None:
            video = out / VIDEO_PATH.format(
                episode_chunk=chunk, video_key=VIDEO_KEY, episode_index=i
            )
            video.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(episode.video, video)
            stats[VIDEO_KEY] = _image_stats(episode_frames)
        episode_rows.append({"episode_index": i, "tasks": [TASK], "length": episode.steps})
        stats_rows.append({"episode_index": i, "stats": stats})
        offset += episode.steps
    info = {
        "codebase_version": CODEBASE_VERSION,
        "robot_type": ROBOT_TYPES[episodes[0].config.episode.backend],
        "total_episodes": len(episodes),
        "total_frames": offset,
        "total_tasks": 1,
        "total_videos": len(episodes) if with_video else 0,
        "total_chunks": (len(episodes) - 1) // CHUNKS_SIZE + 1,
        "chunks_size": CHUNKS_SIZE,
        "fps": fps,
        "splits": {"train": f"0:{len(episodes)}"},
        "data_path": DATA_PATH,
        "video_path": VIDEO_PATH if with_video else None,
        "features": info_features,
    }
    (out / "meta" / "info.json").write_text(json.dumps(info, indent=4) + "\n", encoding="utf-8")
    _write_jsonl(out / "meta" / "episodes.jsonl", episode_rows)
    _write_jsonl(out / "meta" / "episodes_stats.jsonl", stats_rows)
    _write_jsonl(out / "meta" / "tasks.jsonl", [{"task_index": 0, "task": TASK}])
    return out
