"""Export a recorded episode (``RUN_DIR/episode.jsonl`` + ``summary.json``) as a ROS bag.

Uses the pure-Python ``rosbags`` package (no ROS install needed) and the same topics and layouts
as the live node (:mod:`sapomdp.ros.bridge`), so ``rosbag play``, ``ros2 bag play`` or Foxglove
replay an episode exactly as the node would have published it:

- ROS 1 ``.bag`` (format ``ros1``): Noetic message definitions, ROS 1 serialisation.
- rosbag2 with MCAP storage (format ``mcap``): a directory holding ``<name>.mcap`` and
  ``metadata.yaml``, Humble message definitions, CDR serialisation.

Message time (bag record time and header stamps) is ``start_time_s + time_s`` of each step,
in seconds since the Unix epoch; ``start_time_s`` defaults to the episode file's modification
time minus the episode's duration, i.e. roughly when the episode was recorded.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.autonomy.run_directory import (
    EPISODE_FILE,
    SUMMARY_FILE,
    read_step_lines,
    read_summary,
    summary_says_interrupted,
)
from sapomdp.errors import UserError
from sapomdp.ros.bridge import (
    DEFAULT_FRAME_ID,
    DEFAULT_NODE_NAME,
    RECORDED_INPUTS,
    MarkerPayload,
    StepMessages,
    StepState,
    Topic,
    Vec3,
    split_stamp,
    step_messages,
    topic_name,
)

#: Control period assumed when an episode has a single step and its summary gives no ``dt`` (s).
FALLBACK_DT_S = 0.1


class BagFormat(StrEnum):
    """Output formats of :func:`export_bag`."""

    ROS1 = "ros1"
    MCAP = "mcap"
    BOTH = "both"


@dataclass(frozen=True)
class Episode:
    """A recorded episode: the objects (name, position in m), the true goal and every step."""

    run_dir: Path
    object_names: tuple[str, ...]
    object_positions: tuple[Vec3, ...]
    true_goal: str | None
    dt: float
    steps: tuple[StepState, ...]
    #: the run was stopped (Ctrl-C, SIGTERM) before its episode ended
    interrupted: bool = False


def _vec3(value: Any, where: str) -> Vec3:
    if (
        not isinstance(value, list)
        or len(value) != 3
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
        or not all(math.isfinite(float(v)) for v in value)
    ):
        raise UserError(f"{where}: expected [x, y, z] as 3 finite numbers (m), got {value!r}")
    return (float(value[0]), float(value[1]), float(value[2]))


def _number(
    record: Mapping[str, Any], key: str, where: str, optional: bool = False
) -> float | None:
    value = record.get(key)
    if value is None and optional:
        return None
    if not isinstance(value, int | float) or isinstance(value, bool) or not math.isfinite(value):
        raise UserError(f"{where}: {key!r} must be a finite number, got {value!r}")
    return float(value)


def load_episode(run_dir: str | Path) -> Episode:
    """Read and validate a run directory.

    Raises:
        UserError: a file is missing or a record is malformed (the message names file and line).
    """
    run = Path(run_dir)
    if not run.is_dir():
        raise UserError(f"{run} is not a directory (expected a run directory from `sapomdp demo`)")
    summary = read_summary(run)
    objects = summary.get("objects")
    if not isinstance(objects, list) or not objects:
        raise UserError(f"{run / SUMMARY_FILE}: 'objects' must be a non-empty list")
    names: list[str] = []
    positions: list[Vec3] = []
    for i, obj in enumerate(objects):
        where = f"{run / SUMMARY_FILE}: objects[{i}]"
        if not isinstance(obj, dict) or not isinstance(obj.get("name"), str) or not obj["name"]:
            raise UserError(f"{where}: expected {{'name': str, 'position': [x, y, z]}}")
        names.append(obj["name"])
        positions.append(_vec3(obj.get("position"), f"{where}.position"))
    if len(set(names)) != len(names):
        raise UserError(f"{run / SUMMARY_FILE}: object names repeat: {names}")
    true_goal = summary.get("true_goal")
    if true_goal is not None and true_goal not in names:
        raise UserError(f"{run / SUMMARY_FILE}: true_goal {true_goal!r} is not one of {names}")

    raw: list[tuple[str, dict[str, Any]]] = list(read_step_lines(run))
    if not raw:
        raise UserError(f"{run / EPISODE_FILE}: no steps recorded")
    summary_dt = summary.get("dt")
    dt = _episode_dt(raw, summary_dt, run)
    steps = tuple(_step(where, rec, names, positions, dt) for where, rec in raw)
    interrupted = summary_says_interrupted(summary)
    return Episode(run, tuple(names), tuple(positions), true_goal, dt, steps, interrupted)


def _episode_dt(raw: Sequence[tuple[str, dict[str, Any]]], summary_dt: Any, run: Path) -> float:
    if summary_dt is not None:
        if not isinstance(summary_dt, int | float) or not summary_dt > 0:
            raise UserError(f"{run / SUMMARY_FILE}: 'dt' must be a positive number of seconds")
        return float(summary_dt)
    first_where, first = raw[0]
    last_where, last = raw[-1]
    t0, t1 = _number(first, "t", first_where), _number(last, "t", last_where)
    s0, s1 = _number(first, "time_s", first_where), _number(last, "time_s", last_where)
    assert t0 is not None and t1 is not None and s0 is not None and s1 is not None
    if t1 > t0 and s1 > s0:
        return (s1 - s0) / (t1 - t0)
    if t0 > 0 and s0 > 0:
        return s0 / t0
    return FALLBACK_DT_S


def _step(
    where: str, rec: Mapping[str, Any], names: Sequence[str], positions: Sequence[Vec3], dt: float
) -> StepState:
    t = rec.get("t")
    if not isinstance(t, int) or isinstance(t, bool) or t < 0:
        raise UserError(f"{where}: 't' must be a non-negative integer step, got {t!r}")
    time_s = _number(rec, "time_s", where)
    assert time_s is not None
    if time_s < 0:
        raise UserError(f"{where}: 'time_s' must be non-negative, got {time_s}")
    op = rec.get("operator_input")
    if op not in RECORDED_INPUTS:
        raise UserError(
            f"{where}: 'operator_input' must be one of {list(RECORDED_INPUTS)}, got {op!r}"
        )
    action = rec.get("robot_action")
    if not isinstance(action, str):
        raise UserError(f"{where}: 'robot_action' must be a string, got {action!r}")
    belief = rec.get("belief")
    if not isinstance(belief, dict) or set(belief) != set(names):
        raise UserError(f"{where}: 'belief' must map exactly the objects {list(names)} to numbers")
    probs = []
    for name in names:
        p = belief[name]
        if not isinstance(p, int | float) or isinstance(p, bool) or not 0.0 <= p <= 1.0:
            raise UserError(f"{where}: belief[{name!r}] must be a probability, got {p!r}")
        probs.append(float(p))
    entropy = _number(rec, "entropy_bits", where)
    assert entropy is not None
    return StepState(
        t=t,
        time_s=time_s,
        ee_position=_vec3(rec.get("ee_position"), f"{where}: ee_position"),
        operator_input=op,
        robot_action=action,
        command_m=_vec3(rec.get("command"), f"{where}: command"),
        dt=dt,
        goal_names=tuple(names),
        goal_positions=tuple(positions),
        probs=tuple(probs),
        entropy_bits=entropy,
        cross_entropy_bits=_number(rec, "cross_entropy_bits", where, optional=True),
    )


# --------------------------------------------------------------------------------------------
# Message construction for a rosbags typestore (ROS 1 Noetic or ROS 2 Humble definitions)

_NUMPY_DTYPES = {
    "bool": np.bool_,
    "int8": np.int8,
    "uint8": np.uint8,
    "byte": np.uint8,
    "char": np.uint8,
    "int16": np.int16,
    "uint16": np.uint16,
    "int32": np.int32,
    "uint32": np.uint32,
    "int64": np.int64,
    "uint64": np.uint64,
    "float32": np.float32,
    "float64": np.float64,
}


class _Builder:
    """Builds rosbags message objects by field name, filling unnamed fields with zeros.

    The same call builds a Noetic or a Humble message although their field sets differ (ROS 2's
    Header has no ``seq``; its Marker has texture fields): only shared fields are ever named.
    """

    def __init__(self, typestore: Any) -> None:
        self.ts = typestore

    def _default(self, node: tuple[Any, Any]) -> Any:
        kind, desc = node
        name = getattr(kind, "name", str(kind))
        if name == "BASE":
            typ = desc[0]
            if typ == "string":
                return ""
            return False if typ == "bool" else (0.0 if typ.startswith("float") else 0)
        if name == "NAME":
            return self.make(desc)
        sub, length = desc
        sub_name = getattr(sub[0], "name", str(sub[0]))
        if sub_name == "BASE" and sub[1][0] in _NUMPY_DTYPES:
            return np.zeros(length if name == "ARRAY" else 0, dtype=_NUMPY_DTYPES[sub[1][0]])
        return [self._default(sub) for _ in range(length)] if name == "ARRAY" else []

    def make(self, typename: str, **values: Any) -> Any:
        _consts, fields = self.ts.fielddefs[typename]
        known = {fname for fname, _ in fields}
        unknown = set(values) - known
        if unknown:
            raise KeyError(f"{typename} has no fields {sorted(unknown)}")
        kwargs = {
            fname: values[fname] if fname in values else self._default(node)
            for fname, node in fields
        }
        return self.ts.types[typename](**kwargs)

    # Convenience constructors -------------------------------------------------------------

    def header(self, stamp_s: float, frame_id: str) -> Any:
        sec, nsec = split_stamp(stamp_s)
        return self.make(
            "std_msgs/msg/Header",
            stamp=self.make("builtin_interfaces/msg/Time", sec=sec, nanosec=nsec),
            frame_id=frame_id,
        )

    def point(self, p: Vec3) -> Any:
        return self.make("geometry_msgs/msg/Point", x=p[0], y=p[1], z=p[2])

    def vector3(self, v: Vec3) -> Any:
        return self.make("geometry_msgs/msg/Vector3", x=v[0], y=v[1], z=v[2])

    def pose(self, p: Vec3) -> Any:
        return self.make(
            "geometry_msgs/msg/Pose",
            position=self.point(p),
            orientation=self.make("geometry_msgs/msg/Quaternion", x=0.0, y=0.0, z=0.0, w=1.0),
        )

    def marker(self, m: MarkerPayload, stamp_s: float, frame_id: str) -> Any:
        r, g, b, a = m.rgba
        return self.make(
            "visualization_msgs/msg/Marker",
            header=self.header(stamp_s, frame_id),
            ns=m.ns.value,
            id=m.id,
            type=int(m.shape),
            action=0,
            pose=self.pose(m.position),
            scale=self.vector3(m.scale),
            color=self.make("std_msgs/msg/ColorRGBA", r=r, g=g, b=b, a=a),
            points=[self.point(p) for p in m.points],
            text=m.text,
        )

    def messages(self, msgs: StepMessages) -> list[tuple[Topic, str, Any]]:
        """``(topic, rosbags type name, message)`` for every topic of one step."""
        stamp, frame = msgs.stamp_s, msgs.frame_id
        n = len(msgs.belief.data)
        dim = self.make(
            "std_msgs/msg/MultiArrayDimension", label=msgs.belief.label, size=n, stride=n
        )
        out: list[tuple[Topic, str, Any]] = [
            (
                Topic.BELIEF,
                "std_msgs/msg/Float64MultiArray",
                self.make(
                    "std_msgs/msg/Float64MultiArray",
                    layout=self.make("std_msgs/msg/MultiArrayLayout", dim=[dim], data_offset=0),
                    data=np.asarray(msgs.belief.data, dtype=np.float64),
                ),
            ),
            (
                Topic.ENTROPY,
                "std_msgs/msg/Float64",
                self.make("std_msgs/msg/Float64", data=msgs.entropy_bits),
            ),
        ]
        if msgs.cross_entropy_bits is not None:
            out.append(
                (
                    Topic.CROSS_ENTROPY,
                    "std_msgs/msg/Float64",
                    self.make("std_msgs/msg/Float64", data=msgs.cross_entropy_bits),
                )
            )
        out += [
            (
                Topic.GOAL,
                "geometry_msgs/msg/PointStamped",
                self.make(
                    "geometry_msgs/msg/PointStamped",
                    header=self.header(stamp, frame),
                    point=self.point(msgs.goal_position),
                ),
            ),
            (
                Topic.COMMAND,
                "geometry_msgs/msg/Twist",
                self.make(
                    "geometry_msgs/msg/Twist",
                    linear=self.vector3(msgs.command_linear),
                    angular=self.vector3((0.0, 0.0, 0.0)),
                ),
            ),
            (
                Topic.EE_POSE,
                "geometry_msgs/msg/PoseStamped",
                self.make(
                    "geometry_msgs/msg/PoseStamped",
                    header=self.header(stamp, frame),
                    pose=self.pose(msgs.ee_position),
                ),
            ),
            (
                Topic.MARKERS,
                "visualization_msgs/msg/MarkerArray",
                self.make(
                    "visualization_msgs/msg/MarkerArray",
                    markers=[self.marker(m, stamp, frame) for m in msgs.markers],
                ),
            ),
            (
                Topic.OPERATOR_INPUT,
                "std_msgs/msg/String",
                self.make("std_msgs/msg/String", data=msgs.operator_input),
            ),
        ]
        return out


# --------------------------------------------------------------------------------------------
# Writing


def default_start_time(episode: Episode) -> float:
    """Roughly when the episode started: the episode file's mtime minus its duration (Unix s)."""
    mtime = (episode.run_dir / EPISODE_FILE).stat().st_mtime
    return max(1.0, mtime - episode.steps[-1].time_s)


def output_paths(run_dir: Path, fmt: BagFormat, out: Path | None) -> dict[BagFormat, Path]:
    """Where each format goes. ``ros1``: the ``.bag`` file (default ``RUN_DIR/episode.bag``);
    ``mcap``: the rosbag2 directory (default ``RUN_DIR/episode_rosbag2``); ``both``: ``out`` is a
    stem (a trailing ``.bag`` is dropped) giving ``<stem>.bag`` and ``<stem>_rosbag2``."""
    if fmt is BagFormat.ROS1:
        return {BagFormat.ROS1: out if out is not None else run_dir / "episode.bag"}
    if fmt is BagFormat.MCAP:
        return {BagFormat.MCAP: out if out is not None else run_dir / "episode_rosbag2"}
    stem = (
        run_dir / "episode"
        if out is None
        else (out.with_suffix("") if out.suffix == ".bag" else out)
    )
    return {
        BagFormat.ROS1: stem.with_name(stem.name + ".bag"),
        BagFormat.MCAP: stem.with_name(stem.name + "_rosbag2"),
    }


def _frames(episode: Episode, start_time_s: float, frame_id: str) -> Iterator[StepMessages]:
    for step in episode.steps:
        yield step_messages(step, start_time_s + step.time_s, frame_id)


def _write_messages(
    episode: Episode,
    writer: Any,
    builder: _Builder,
    serialize: Callable[[Any, str], bytes],
    start_time_s: float,
    node_name: str,
    frame_id: str,
) -> None:
    """Write every step's messages through an open rosbags writer (ROS 1 or rosbag2 alike)."""
    connections: dict[Topic, Any] = {}
    for msgs in _frames(episode, start_time_s, frame_id):
        stamp_ns = round(msgs.stamp_s * 1e9)
        for topic, typename, message in builder.messages(msgs):
            if topic not in connections:
                connections[topic] = writer.add_connection(
                    topic_name(topic, node_name), typename, typestore=builder.ts
                )
            writer.write(connections[topic], stamp_ns, serialize(message, typename))


def _write_ros1(
    episode: Episode, path: Path, start_time_s: float, node_name: str, frame_id: str
) -> None:
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    builder = _Builder(get_typestore(Stores.ROS1_NOETIC))
    with Writer(path) as writer:
        _write_messages(
            episode, writer, builder, builder.ts.serialize_ros1, start_time_s, node_name, frame_id
        )


def _write_mcap(
    episode: Episode, path: Path, start_time_s: float, node_name: str, frame_id: str
) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    builder = _Builder(get_typestore(Stores.ROS2_HUMBLE))
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        _write_messages(
            episode, writer, builder, builder.ts.serialize_cdr, start_time_s, node_name, frame_id
        )


def export_bag(
    run_dir: str | Path,
    fmt: BagFormat = BagFormat.ROS1,
    out: str | Path | None = None,
    *,
    start_time_s: float | None = None,
    node_name: str = DEFAULT_NODE_NAME,
    frame_id: str = DEFAULT_FRAME_ID,
) -> dict[BagFormat, Path]:
    """Write ``run_dir``'s episode as a ROS 1 bag and/or a rosbag2 MCAP; return the paths.

    Args:
        run_dir: a run directory with ``episode.jsonl`` and ``summary.json``.
        fmt: which format(s) to write.
        out: output path (see :func:`output_paths`); existing outputs are not overwritten.
        start_time_s: Unix time (s) of the episode's ``time_s = 0``; default
            :func:`default_start_time`.
        node_name: topics are ``/<node_name>/<topic>``, as the live node publishes them.
        frame_id: header frame of the stamped messages and markers.

    Raises:
        UserError: malformed run directory, an output that exists, or a bad start time.
    """
    try:
        from rosbags.rosbag1 import Writer as _Check  # noqa: F401
    except ImportError as exc:
        raise UserError(
            "exporting bags needs the rosbags package: pip install 'sapomdp[ros]'"
        ) from exc
    episode = load_episode(run_dir)
    start = default_start_time(episode) if start_time_s is None else float(start_time_s)
    if not (math.isfinite(start) and start > 0):
        raise UserError(f"start time must be a positive Unix time in s, got {start_time_s}")
    paths = output_paths(episode.run_dir, fmt, None if out is None else Path(out))
    for path in paths.values():
        if path.exists():
            raise UserError(f"{path} exists; remove it or choose another --out")
        path.parent.mkdir(parents=True, exist_ok=True)
    if BagFormat.ROS1 in paths:
        _write_ros1(episode, paths[BagFormat.ROS1], start, node_name, frame_id)
    if BagFormat.MCAP in paths:
        _write_mcap(episode, paths[BagFormat.MCAP], start, node_name, frame_id)
    return paths
