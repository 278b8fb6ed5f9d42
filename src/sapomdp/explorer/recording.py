"""An episode as a Rerun recording: every step on the ``step`` timeline (and simulated time on
``sim_time``), one entity per channel (:data:`CHANNELS`), and the layout of the viewer.

Positions are in the SAPOMDP workspace frame, m (the scene view's axes). Used for recorded
runs (:func:`record_episode`) and live ones (:class:`EpisodeRecorder` per step).
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from sapomdp.autonomy.arbitration import ArbitrationMode, arbitration_mode
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.config import SAConfig
from sapomdp.explorer.episodes import Episode, Timing

#: The application id every explorer recording carries.
APPLICATION_ID = "sapomdp"
#: Timelines: the control step (``t`` of ``episode.jsonl``) and simulated time.
STEP_TIMELINE, TIME_TIMELINE = "step", "sim_time"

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
    OBJECTS, END_EFFECTOR, EE_PATH, COMMAND, BELIEF_BARS, BELIEF_HISTORY, ENTROPY,
    CROSS_ENTROPY, OPERATOR_INPUT, OPERATOR_VELOCITY, ROBOT_ACTION, ARBITRATION_WEIGHT,
    GRASP_PHASE, PLANNING_MS, ROOT_CHILDREN,
)  # fmt: skip

#: An object's colour at belief 0 and at belief 1 (RGB); linear in between.
LOW_BELIEF_RGB = np.array([190, 190, 190], dtype=np.float64)
HIGH_BELIEF_RGB = np.array([214, 39, 40], dtype=np.float64)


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


def root_children_markdown(actions: Sequence[str], timing: Timing | None) -> str:
    """The decision's root children as a Markdown table (action, visits, Q), best Q first."""
    if timing is None or timing.visits is None or timing.q_values is None:
        return "The planner reported no search tree for this decision."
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


class EpisodeRecorder:
    """Logs one episode's steps to a recording stream.

    Args:
        stream: the recording (a file, a gRPC server or a live viewer behind it).
        config: the run's configuration (objects, goal points, actions, arbitration).
        video: the episode's camera video (:meth:`log_video`; frame ``i`` ↔ the ``i``-th
            step).
    """

    def __init__(self, stream: rr.RecordingStream, config: SAConfig, video: Path | None) -> None:
        self.stream = stream
        model = SharedAutonomyPOMDP.from_config(config)
        self.names = tuple(config.object_names)
        self.actions = tuple(model.action_names())
        self.positions = np.array([o.position for o in config.scene.objects], dtype=np.float64)
        #: object position − goal point of each configured object, and of one that appeared
        self._object_offsets = dict(
            zip(self.names, self.positions - model.environment.goals, strict=True)
        )
        self._new_offset = np.array([0.0, 0.0, -config.scene.hover_height])
        self.mode = arbitration_mode(config.planner.kind)
        self.fixed_weight = config.arbitration.weight
        x0, y0, z0 = config.scene.ee_start
        self._path: list[tuple[float, float, float]] = [(x0, y0, z0)]
        self._previous_timing: Timing | None = None
        self._video = video
        self._log_static(np.asarray(model.environment.goals, dtype=np.float64))
        # Rerun imports pyarrow.compute (≈ 1 s) on the first bar chart: pay it here, in the
        # set-up, rather than in the first control step
        importlib.import_module("pyarrow.compute")

    def _log_static(self, goals: np.ndarray) -> None:
        s = self.stream
        s.log(
            GOAL_POINTS,
            rr.Points3D(goals, radii=0.004, colors=[60, 60, 60]),
            static=True,
        )
        s.log(BELIEF_HISTORY, rr.SeriesLines(names=list(self.names)), static=True)
        s.log(ENTROPY, rr.SeriesLines(names="entropy (bits)"), static=True)
        s.log(CROSS_ENTROPY, rr.SeriesLines(names="cross-entropy (bits)"), static=True)
        s.log(ARBITRATION_WEIGHT, rr.SeriesLines(names="robot share α"), static=True)
        s.log(OPERATOR_VELOCITY, rr.SeriesLines(names=["vx", "vy", "vz"]), static=True)
        s.log(PLANNING_MS, rr.SeriesLines(names="planning (ms)"), static=True)

    def log_step(
        self, record: StepRecord, timing: Timing | None, mode: ArbitrationMode | None = None
    ) -> None:
        """Log ``record`` at its step; ``timing`` is the decision at its end (planning time,
        root statistics). The robot's share uses the decision before (its action) and the
        arbitration in force, ``mode`` (default: the configured planner's; a teleop session
        with assistance switched off arbitrates as direct teleoperation)."""
        s = self.stream
        s.set_time(STEP_TIMELINE, sequence=record.t)
        s.set_time(TIME_TIMELINE, duration=record.time_s)
        # the bars and the history keep the configured objects (one that vanished at 0); the
        # scene shows every object where the step's goal points put it (docs/moving-goals.md)
        probs = [record.belief.get(name, 0.0) for name in self.names]
        shown, positions = self.names, self.positions
        if record.goal_points is not None:
            shown = tuple(record.goal_points)
            positions = np.array(
                [
                    np.add(point, self._object_offsets.get(name, self._new_offset))
                    for name, point in record.goal_points.items()
                ]
            )
        shown_probs = [record.belief.get(name, 0.0) for name in shown]
        s.log(
            OBJECTS,
            rr.Points3D(
                positions,
                colors=belief_colors(shown_probs),
                radii=[0.008 + 0.02 * p for p in shown_probs],
                labels=[f"{n} {p:.2f}" for n, p in zip(shown, shown_probs, strict=True)],
            ),
        )
        start = self._path[-1]
        self._path.append(record.ee_position)
        s.log(END_EFFECTOR, rr.Points3D([record.ee_position], radii=0.008, colors=[31, 119, 180]))
        s.log(EE_PATH, rr.LineStrips3D([self._path], colors=[31, 119, 180], radii=0.002))
        s.log(
            COMMAND, rr.Arrows3D(origins=[start], vectors=[record.command], colors=[255, 127, 14])
        )
        s.log(BELIEF_BARS, rr.BarChart(probs))
        s.log(BELIEF_HISTORY, rr.Scalars(probs))
        s.log(ENTROPY, rr.Scalars(record.entropy_bits))
        if record.cross_entropy_bits is not None:
            s.log(CROSS_ENTROPY, rr.Scalars(record.cross_entropy_bits))
        goal = "" if record.operator_goal is None else f" (goal {record.operator_goal})"
        s.log(OPERATOR_INPUT, rr.TextLog(f"input {record.operator_input}{goal}", level="INFO"))
        if record.operator_velocity is not None:
            s.log(OPERATOR_VELOCITY, rr.Scalars(list(record.operator_velocity)))
        s.log(ROBOT_ACTION, rr.TextLog(f"robot {record.robot_action}", level="DEBUG"))
        in_force = self.mode if mode is None else mode
        share = robot_share(record, in_force, self.fixed_weight, self._previous_timing)
        if share is not None:
            s.log(ARBITRATION_WEIGHT, rr.Scalars(share))
        if record.grasp_phase is not None or record.grasp is not None:
            phase = record.grasp_phase or "decided"
            s.log(GRASP_PHASE, rr.TextLog(f"grasp {record.grasp}: {phase}", level="WARN"))
        elif record.grasp_ignored:
            s.log(GRASP_PHASE, rr.TextLog("grasp ignored: nothing within reach", level="WARN"))
        if timing is not None:
            s.log(PLANNING_MS, rr.Scalars(timing.planning_ms))
        s.log(
            ROOT_CHILDREN,
            rr.TextDocument(
                root_children_markdown(self.actions, timing), media_type=rr.MediaType.MARKDOWN
            ),
        )
        self._previous_timing = timing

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
        """Flush what was logged."""
        self.stream.flush()


def new_stream(label: str) -> rr.RecordingStream:
    """A recording stream for one episode (its recording name is ``label``)."""
    stream = rr.RecordingStream(APPLICATION_ID)
    stream.send_recording_name(label)
    return stream


def record_episode(stream: rr.RecordingStream, episode: Episode) -> None:
    """Log every step of a recorded episode to ``stream``."""
    recorder = EpisodeRecorder(stream, episode.config, episode.video)
    recorder.log_video([record.t for record in episode.records])
    direct = ArbitrationMode.OPERATOR_ONLY
    for record, assisted in zip(episode.records, episode.assistance, strict=True):
        mode = None if assisted else direct
        recorder.log_step(record, episode.timings.get(record.t), mode)
    recorder.finish()
