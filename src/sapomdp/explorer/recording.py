"""An episode as a Rerun recording: every step on the ``step`` timeline (and simulated time on
``sim_time``), one entity per channel (:data:`CHANNELS`), and the layout of the viewer.

Positions are in the SAPOMDP workspace frame, m (the scene view's axes). Steps are gathered and
sent as columns (one ``send_columns`` per channel and batch, not one ``log`` per channel and
step): a recorded run in one batch (:func:`record_episode`), a live one every
:data:`LIVE_BATCH_STEPS` steps and at most every :data:`LIVE_BATCH_INTERVAL_S` of wall time
(:class:`EpisodeRecorder`): a batch costs about 6 ms whatever its size, so a loop faster than
real time (the demo) sends fewer, larger batches, and a viewer is never more than about half a
second behind.

The goal points are those a step recorded (``goal_points`` in ``episode.jsonl``: objects that
moved, appeared or vanished) or else the configured ones; they are logged at the first step and
again whenever they change, and each object is drawn its configured height below its goal
point (``scene.hover_height`` for an object not in the configuration).
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb

from sapomdp.autonomy.arbitration import ArbitrationMode, arbitration_mode
from sapomdp.autonomy.geometry import goal_points
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.config import SAConfig
from sapomdp.explorer.episodes import Episode, GoalPoints, Timing

#: The application id every explorer recording carries.
APPLICATION_ID = "sapomdp"
#: Timelines: the control step (``t`` of ``episode.jsonl``) and simulated time.
STEP_TIMELINE, TIME_TIMELINE = "step", "sim_time"
#: Steps a live recorder gathers before it sends them (0.5 s of the 10 Hz loop) ...
LIVE_BATCH_STEPS = 5
#: ... and the wall time, s, that must have passed since it last sent (measured on the Sawyer
#: demo, which runs about 5x real time: 1.7 ms of recorder time per step in batches of 5 steps,
#: 0.65 ms in batches of 20; docs/benchmarks.md, the run explorer).
LIVE_BATCH_INTERVAL_S = 0.5

#: Entity paths, one per channel.
OBJECTS = "scene/objects"
GOAL_POINTS = "scene/goal_points"
END_EFFECTOR = "scene/end_effector"
EE_PATH = "scene/ee_path"
COMMAND = "scene/command"
CAMERA = "camera"
BELIEF_BARS = "belief/bars"
BELIEF_HISTORY = "belief/history"  #: one series per object, in object order
ENTROPY = "metrics/entropy_bits"
CROSS_ENTROPY = "metrics/cross_entropy_bits"
OPERATOR_INPUT = "operator/input"
OPERATOR_VELOCITY = "operator/velocity"
ROBOT_ACTION = "robot/action"
ARBITRATION_WEIGHT = "robot/arbitration_weight"
GRASP_PHASE = "grasp/phase"
PLANNING_MS = "planner/planning_ms"
ROOT_CHILDREN = "planner/root_children"

#: Every per-step channel (the read-back test checks each against ``episode.jsonl``).
CHANNELS = (
    OBJECTS, GOAL_POINTS, END_EFFECTOR, EE_PATH, COMMAND, BELIEF_BARS, BELIEF_HISTORY, ENTROPY,
    CROSS_ENTROPY, OPERATOR_INPUT, OPERATOR_VELOCITY, ROBOT_ACTION, ARBITRATION_WEIGHT,
    GRASP_PHASE, PLANNING_MS, ROOT_CHILDREN,
)  # fmt: skip

#: An object's colour at belief 0 and at belief 1 (RGB); linear in between.
LOW_BELIEF_RGB = np.array([190, 190, 190], dtype=np.float64)
HIGH_BELIEF_RGB = np.array([214, 39, 40], dtype=np.float64)
#: Colours (RGB) of the goal points, the end effector and its path, the command arrow.
GOAL_RGB, EE_RGB, COMMAND_RGB = (60, 60, 60), (31, 119, 180), (255, 127, 14)
#: Radii, m: goal points, the end effector, the path; an object's is 0.008 + 0.02·belief.
GOAL_RADIUS, EE_RADIUS, PATH_RADIUS = 0.004, 0.008, 0.002


def belief_colors(probs: Sequence[float]) -> np.ndarray:
    """RGB (n, 3) uint8 for objects of belief ``probs``: grey (0) to red (1)."""
    p = np.clip(np.asarray(probs, dtype=np.float64), 0.0, 1.0)[:, None]
    return np.round(LOW_BELIEF_RGB + p * (HIGH_BELIEF_RGB - LOW_BELIEF_RGB)).astype(np.uint8)


def timing_of(record: StepRecord) -> Timing:
    """The :class:`Timing` of a live step (what ``timings.jsonl`` will hold for it)."""
    info = record.planner_info
    visits, q = info.get("visits"), info.get("q_values")
    weight, sims = info.get("arbitration_weight"), info.get("simulations")
    return Timing(
        t=record.t,
        planning_ms=record.planning_ms,
        simulations=None if sims is None else int(sims),
        visits=None if visits is None else tuple(int(v) for v in visits),
        q_values=None if q is None else tuple(float(v) for v in q),
        arbitration_weight=None if weight is None else float(weight),
    )


def robot_share(
    record: StepRecord, mode: ArbitrationMode, fixed_weight: float, timing: Timing | None
) -> float | None:
    """The robot's share α of the step's command: ``fixed`` arbitration gives the robot the
    whole command while the operator is silent (or asks for a grasp) and α while a key or a
    stick is held; ``confidence`` uses the weight the policy reported for its decision (the
    previous step's timing; ``None`` when it is not recorded); direct teleoperation 0."""
    if mode is ArbitrationMode.OPERATOR_ONLY:
        return 0.0
    if mode is ArbitrationMode.CONFIDENCE:
        return None if timing is None else timing.arbitration_weight
    pressed = record.operator_input not in ("none", "grasp") or record.operator_velocity
    return fixed_weight if pressed else 1.0


def root_children_markdown(
    actions: Sequence[str], timing: Timing | None, record: StepRecord
) -> str:
    """The root children of the decision after ``record``'s step as a Markdown table (action,
    visits, Q; best Q first), or why there is none: the step decided a grasp or moved in its
    motion (no decision follows), or the planner reported no search tree."""
    if record.grasp is not None:
        phase = "decided" if record.grasp_phase is None else f"in its {record.grasp_phase} phase"
        return f"No decision after step {record.t}: the grasp of {record.grasp} is {phase}."
    if timing is None or timing.visits is None or timing.q_values is None:
        return f"The planner reported no search tree for the decision after step {record.t}."
    rows = sorted(
        zip(actions, timing.visits, timing.q_values, strict=True),
        key=lambda row: (row[1] == 0, -row[2]),
    )
    lines = [
        f"Root of the decision after step {timing.t} ({timing.simulations} simulations)",
        "",
        "| action | visits | Q |",
        "| --- | ---: | ---: |",
    ]
    lines += [f"| {a} | {n} | {q:.3f} |" if n else f"| {a} | 0 | – |" for a, n, q in rows]
    return "\n".join(lines)


def blueprint(has_video: bool, names: Sequence[str]) -> rrb.Blueprint:
    """The explorer's layout: scene (and camera) | belief (bars in the order of ``names``),
    history, entropy | inputs and actions, arbitration weight, planning time, the decision's
    root children."""
    order = ", ".join(f"{i} {name}" for i, name in enumerate(names))
    scene: list[rrb.Spatial3DView | rrb.Spatial2DView] = [
        rrb.Spatial3DView(origin="/scene", name="Scene (workspace, m)")
    ]
    if has_video:
        scene.append(rrb.Spatial2DView(origin=f"/{CAMERA}", name="Camera"))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(*scene),
            rrb.Vertical(
                rrb.BarChartView(origin=f"/{BELIEF_BARS}", name=f"Belief ({order})"),
                rrb.TimeSeriesView(origin=f"/{BELIEF_HISTORY}", name="Belief history"),
                rrb.TimeSeriesView(origin="/metrics", name="Entropy, cross-entropy (bits)"),
            ),
            rrb.Vertical(
                rrb.TextLogView(
                    origin="/",
                    contents=["/operator/input", "/robot/action", "/grasp/**"],
                    name="Inputs, actions, grasp",
                ),
                rrb.TimeSeriesView(
                    origin="/",
                    contents=[f"/{ARBITRATION_WEIGHT}", f"/{OPERATOR_VELOCITY}"],
                    name="Robot share, operator velocity",
                ),
                rrb.TimeSeriesView(origin=f"/{PLANNING_MS}", name="Planning (ms)"),
                rrb.TextDocumentView(origin=f"/{ROOT_CHILDREN}", name="Root children"),
            ),
            column_shares=[2, 2, 2],
        ),
        collapse_panels=True,
    )


def episode_names(config: SAConfig, steps: Iterable[Mapping[str, float]]) -> list[str]:
    """Every object a belief of the episode covers: the configured ones, then those that
    appeared, in the order they did."""
    names = list(config.object_names)
    for belief in steps:
        names += [name for name in belief if name not in names]
    return names


@dataclass(frozen=True)
class _Row:
    """One step, ready to be sent: what every channel shows at it (``None``: nothing)."""

    t: int
    time_s: float
    objects: tuple[str, ...]
    object_positions: np.ndarray  # (n, 3)
    object_probs: np.ndarray  # (n,)
    goals: np.ndarray | None  # (n_goals, 3) where the goal points changed
    ee: tuple[float, float, float]
    path_length: int  # points of the path so far (the recorder's list)
    arrow_origin: tuple[float, float, float]
    command: tuple[float, float, float]
    probs: np.ndarray  # over the recorder's names (0 for one not in the goal set)
    entropy_bits: float
    cross_entropy_bits: float | None
    input_text: str
    velocity: tuple[float, float, float] | None
    action_text: str
    share: float | None
    grasp_text: str | None
    planning_ms: float | None
    root_children: str


class EpisodeRecorder:
    """Logs one episode's steps to a recording stream, in batches of columns.

    Args:
        stream: the recording (a file, a gRPC server or a live viewer behind it).
        config: the run's configuration (objects, goal points, actions, arbitration).
        video: the episode's camera video (:meth:`log_video`; frame ``i`` ↔ the ``i``-th
            step).
        names: every object of the episode, bars and series in this order (default: the
            configured ones; objects that appear later are added at the end, and the layout,
            whose bar chart names the bars, is sent again with them).
        batch_steps: steps gathered before they are sent (:meth:`finish` sends the rest).
        batch_interval_s: wall time, s, since the last send before the next (with at least
            ``batch_steps`` gathered); 0 sends every ``batch_steps`` steps.
        clock: the wall clock, s (monotonic).
    """

    def __init__(
        self,
        stream: rr.RecordingStream,
        config: SAConfig,
        video: Path | None,
        names: Sequence[str] | None = None,
        batch_steps: int = LIVE_BATCH_STEPS,
        batch_interval_s: float = LIVE_BATCH_INTERVAL_S,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if batch_steps < 1:
            raise ValueError(f"batch_steps must be >= 1, got {batch_steps}")
        if not batch_interval_s >= 0.0:
            raise ValueError(f"batch_interval_s must be >= 0, got {batch_interval_s}")
        self.stream = stream
        self.batch_steps = batch_steps
        self.batch_interval_s = batch_interval_s
        self._clock = clock
        self._sent_at = clock()
        model = SharedAutonomyPOMDP.from_config(config)
        self.names = list(config.object_names if names is None else names)
        self.actions = tuple(model.action_names())
        self.mode = arbitration_mode(config.planner.kind)
        self.fixed_weight = config.arbitration.weight
        configured = goal_points(config)
        self._configured: GoalPoints = {
            o.name: (float(p[0]), float(p[1]), float(p[2]))
            for o, p in zip(config.scene.objects, configured, strict=True)
        }
        #: how far below its goal point each configured object is drawn (m, workspace z)
        self._drop = {
            o.name: float(p[2] - o.position[2])
            for o, p in zip(config.scene.objects, configured, strict=True)
        }
        self._hover = float(config.scene.hover_height)
        self._goals_sent: GoalPoints | None = None
        x0, y0, z0 = config.scene.ee_start
        self._path: list[tuple[float, float, float]] = [(x0, y0, z0)]
        self._previous_timing: Timing | None = None
        self._rows: list[_Row] = []
        self._video = video
        self._log_series_names()
        # Rerun imports pyarrow.compute (≈ 1 s) on the first bar chart: pay it here, in the
        # set-up, rather than in the first control step
        importlib.import_module("pyarrow.compute")

    def _log_series_names(self) -> None:
        s = self.stream
        s.log(BELIEF_HISTORY, rr.SeriesLines(names=list(self.names)), static=True)
        s.log(ENTROPY, rr.SeriesLines(names="entropy (bits)"), static=True)
        s.log(CROSS_ENTROPY, rr.SeriesLines(names="cross-entropy (bits)"), static=True)
        s.log(ARBITRATION_WEIGHT, rr.SeriesLines(names="robot share α"), static=True)
        s.log(OPERATOR_VELOCITY, rr.SeriesLines(names=["vx", "vy", "vz"]), static=True)
        s.log(PLANNING_MS, rr.SeriesLines(names="planning (ms)"), static=True)

    def log_step(
        self,
        record: StepRecord,
        timing: Timing | None,
        mode: ArbitrationMode | None = None,
        goals: GoalPoints | None = None,
    ) -> None:
        """Log ``record`` at its step; ``timing`` is the decision at its end (planning time,
        root statistics). The robot's share uses the decision before (its action) and the
        arbitration in force, ``mode`` (default: the configured planner's; a teleop session
        with assistance switched off arbitrates as direct teleoperation). ``goals``: the
        step's goal points when they are not the configured ones (``goal_points`` of its
        ``episode.jsonl`` line)."""
        in_force = self._configured if goals is None else goals
        new = [name for name in record.belief if name not in self.names]
        if new:  # objects appeared (live): their bars and series follow the others'
            self.flush()
            self.names += new
            self.stream.log(BELIEF_HISTORY, rr.SeriesLines(names=list(self.names)), static=True)
            self.stream.send_blueprint(blueprint(self._video is not None, self.names))
        objects = tuple(in_force)
        points = np.array([in_force[name] for name in objects], dtype=np.float64)
        drops = [self._drop.get(name, self._hover) for name in objects]
        positions = points - np.column_stack([np.zeros((len(objects), 2)), drops])
        start = self._path[-1]
        self._path.append(record.ee_position)
        goal = "" if record.operator_goal is None else f" (goal {record.operator_goal})"
        share = robot_share(
            record, self.mode if mode is None else mode, self.fixed_weight, self._previous_timing
        )
        if record.grasp_phase is not None or record.grasp is not None:
            grasp: str | None = f"grasp {record.grasp}: {record.grasp_phase or 'decided'}"
        elif record.grasp_ignored:
            grasp = "grasp ignored: nothing within reach"
        else:
            grasp = None
        changed = in_force != self._goals_sent
        self._goals_sent = in_force
        self._rows.append(
            _Row(
                t=record.t,
                time_s=record.time_s,
                objects=objects,
                object_positions=positions,
                object_probs=np.array([record.belief.get(n, 0.0) for n in objects]),
                goals=points if changed else None,
                ee=record.ee_position,
                path_length=len(self._path),
                arrow_origin=start,
                command=record.command,
                probs=np.array([record.belief.get(n, 0.0) for n in self.names]),
                entropy_bits=record.entropy_bits,
                cross_entropy_bits=record.cross_entropy_bits,
                input_text=f"input {record.operator_input}{goal}",
                velocity=record.operator_velocity,
                action_text=f"robot {record.robot_action}",
                share=share,
                grasp_text=grasp,
                planning_ms=None if timing is None else timing.planning_ms,
                root_children=root_children_markdown(self.actions, timing, record),
            )
        )
        self._previous_timing = timing
        due = self._clock() - self._sent_at >= self.batch_interval_s
        if len(self._rows) >= self.batch_steps and due:
            self.flush()

    def flush(self) -> None:
        """Send the steps gathered so far, one batch of columns per channel."""
        rows, self._rows = self._rows, []
        if rows:
            _send(self.stream, rows, self._path)
            self._sent_at = self._clock()

    def log_video(self, steps: Sequence[int]) -> None:
        """Log the camera video (if any), frame ``i`` at ``steps[i]``; before the steps, so
        that a viewer shows the camera as soon as the first steps arrive."""
        if self._video is None or not steps:
            return
        asset = rr.AssetVideo(path=self._video)
        self.stream.log(CAMERA, asset, static=True)
        frames = asset.read_frame_timestamps_nanos()[: len(steps)]
        self.stream.send_columns(
            CAMERA,
            indexes=[rr.TimeColumn(STEP_TIMELINE, sequence=list(steps)[: len(frames)])],
            columns=rr.VideoFrameReference.columns_nanos(frames),
        )

    def finish(self) -> None:
        """Send what is gathered and flush the stream."""
        self.flush()
        self.stream.flush()


def _indexes(rows: Sequence[_Row]) -> list[rr.TimeColumn]:
    return [
        rr.TimeColumn(STEP_TIMELINE, sequence=[r.t for r in rows]),
        rr.TimeColumn(TIME_TIMELINE, duration=[r.time_s for r in rows]),
    ]


def _send(
    stream: rr.RecordingStream, rows: Sequence[_Row], path: Sequence[tuple[float, float, float]]
) -> None:
    """Every channel of ``rows`` as one ``send_columns`` each."""

    def send(entity: str, subset: Sequence[_Row], columns: Iterable[Any]) -> None:
        if subset:
            stream.send_columns(entity, indexes=_indexes(subset), columns=columns)

    counts = [len(r.objects) for r in rows]
    probs = np.concatenate([r.object_probs for r in rows])
    names = [f"{n} {p:.2f}" for r in rows for n, p in zip(r.objects, r.object_probs, strict=True)]
    send(OBJECTS, rows, rr.Points3D.columns(
        positions=np.concatenate([r.object_positions for r in rows]),
        colors=belief_colors(probs), radii=0.008 + 0.02 * probs, labels=names,
    ).partition(counts))  # fmt: skip
    moved = [r for r in rows if r.goals is not None]
    if moved:
        sizes = [len(r.goals) for r in moved if r.goals is not None]
        goals = np.concatenate([r.goals for r in moved if r.goals is not None])
        send(GOAL_POINTS, moved, rr.Points3D.columns(
            positions=goals, radii=np.full(len(goals), GOAL_RADIUS),
            colors=np.tile(GOAL_RGB, (len(goals), 1)).astype(np.uint8),
        ).partition(sizes))  # fmt: skip
    n = len(rows)
    send(END_EFFECTOR, rows, rr.Points3D.columns(
        positions=[r.ee for r in rows], radii=np.full(n, EE_RADIUS),
        colors=np.tile(EE_RGB, (n, 1)).astype(np.uint8),
    ))  # fmt: skip
    send(EE_PATH, rows, rr.LineStrips3D.columns(
        strips=[np.asarray(path[: r.path_length]) for r in rows], radii=np.full(n, PATH_RADIUS),
        colors=np.tile(EE_RGB, (n, 1)).astype(np.uint8),
    ))  # fmt: skip
    send(COMMAND, rows, rr.Arrows3D.columns(
        origins=[r.arrow_origin for r in rows], vectors=[r.command for r in rows],
        colors=np.tile(COMMAND_RGB, (n, 1)).astype(np.uint8),
    ))  # fmt: skip
    send(BELIEF_BARS, rows, [_bar_chart_column([r.probs for r in rows])])
    send(BELIEF_HISTORY, rows, rr.Scalars.columns(
        scalars=np.concatenate([r.probs for r in rows])
    ).partition([len(r.probs) for r in rows]))  # fmt: skip
    send(ENTROPY, rows, rr.Scalars.columns(scalars=[r.entropy_bits for r in rows]))
    with_ce = [r for r in rows if r.cross_entropy_bits is not None]
    cross = [r.cross_entropy_bits for r in with_ce if r.cross_entropy_bits is not None]
    send(CROSS_ENTROPY, with_ce, rr.Scalars.columns(scalars=cross))
    send(OPERATOR_INPUT, rows, rr.TextLog.columns(
        text=[r.input_text for r in rows], level=["INFO"] * n
    ))  # fmt: skip
    stick = [r for r in rows if r.velocity is not None]
    send(OPERATOR_VELOCITY, stick, rr.Scalars.columns(
        scalars=np.array([r.velocity for r in stick], dtype=np.float64).reshape(-1)
    ).partition([3] * len(stick)))  # fmt: skip
    send(ROBOT_ACTION, rows, rr.TextLog.columns(
        text=[r.action_text for r in rows], level=["DEBUG"] * n
    ))  # fmt: skip
    shared = [r for r in rows if r.share is not None]
    shares = [r.share for r in shared if r.share is not None]
    send(ARBITRATION_WEIGHT, shared, rr.Scalars.columns(scalars=shares))
    grasps = [r for r in rows if r.grasp_text is not None]
    send(GRASP_PHASE, grasps, rr.TextLog.columns(
        text=[r.grasp_text for r in grasps if r.grasp_text is not None],
        level=["WARN"] * len(grasps),
    ))  # fmt: skip
    planned = [r for r in rows if r.planning_ms is not None]
    times = [r.planning_ms for r in planned if r.planning_ms is not None]
    send(PLANNING_MS, planned, rr.Scalars.columns(scalars=times))
    send(ROOT_CHILDREN, rows, rr.TextDocument.columns(
        text=[r.root_children for r in rows], media_type=[rr.MediaType.MARKDOWN] * n
    ))  # fmt: skip


def _bar_chart_column(rows: Sequence[np.ndarray]) -> rr.ComponentColumn:
    """``BarChart:values`` for one bar chart per row, built as one Arrow array (Rerun's Python
    SDK converts tensors one at a time, ≈ 1 ms each)."""
    descriptor = rr.BarChart.descriptor_values()
    struct = _tensor_type()
    shape_type, names_type = struct.field("shape").type, struct.field("names").type
    union = struct.field("buffer").type
    n = len(rows)
    lengths = np.array([len(r) for r in rows], dtype=np.uint64)
    offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int32)
    shape = pa.ListArray.from_arrays(
        pa.array(np.arange(n + 1, dtype=np.int32)), pa.array(lengths), type=shape_type
    )
    f64 = [f.name for f in union].index("F64")
    children = [
        pa.ListArray.from_arrays(
            pa.array(offsets), pa.array(np.concatenate(rows).astype(np.float64)), type=f.type
        )
        if i == f64
        else pa.array([], type=f.type)
        for i, f in enumerate(union)
    ]
    kinds = pa.py_buffer(np.full(n, union.type_codes[f64], dtype=np.int8))
    values = pa.Array.from_buffers(
        union, n, [None, kinds, pa.py_buffer(np.arange(n, dtype=np.int32))], children=children
    )
    array = pa.StructArray.from_arrays(
        [shape, pa.nulls(n, type=names_type), values], fields=list(struct)
    )
    return rr.ComponentColumn(descriptor, rr.AnyBatchValue(descriptor, array))


_TENSOR_TYPE: list[pa.StructType] = []


def _tensor_type() -> pa.StructType:
    """Rerun's Arrow type of a tensor (``rerun.components.TensorData``), read once from a bar
    chart of one value."""
    if not _TENSOR_TYPE:
        (batch,) = [
            b
            for b in rr.BarChart(np.zeros(1)).as_component_batches()
            if b.component_descriptor() == rr.BarChart.descriptor_values()
        ]
        _TENSOR_TYPE.append(batch.as_arrow_array().type)
    return _TENSOR_TYPE[0]


def new_stream(label: str) -> rr.RecordingStream:
    """A recording stream for one episode (its recording name is ``label``)."""
    stream = rr.RecordingStream(APPLICATION_ID)
    stream.send_recording_name(label)
    return stream


def record_episode(stream: rr.RecordingStream, episode: Episode) -> None:
    """Log every step of a recorded episode to ``stream`` (in one batch)."""
    names = episode_names(episode.config, (r.belief for r in episode.records))
    recorder = EpisodeRecorder(
        stream, episode.config, episode.video, names, batch_steps=max(1, len(episode.records))
    )
    recorder.log_video([record.t for record in episode.records])
    direct = ArbitrationMode.OPERATOR_ONLY
    steps = zip(episode.records, episode.assistance, episode.goal_points, strict=True)
    for record, assisted, goals in steps:
        mode = None if assisted else direct
        recorder.log_step(record, episode.timings.get(record.t), mode, goals)
    recorder.finish()
