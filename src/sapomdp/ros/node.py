"""The ``sapomdp ros`` node: the shared-control loop as a ROS 1 (rospy, Noetic API) node.

**Inputs.** Operator input is a ``geometry_msgs/Twist`` on ``~input_topic`` (default ``/cmd_vel``,
teleop_twist_keyboard's topic): its linear velocity is the operator's continuous command
(:func:`sapomdp.ros.bridge.twist_to_velocity`, none at or below ``~deadband`` m/s), scored by
direction with the continuous progress likelihood
(:meth:`~sapomdp.autonomy.loop.SharedControlLoop.step_velocity`). The latest valid Twist
counts on every control step until it is older than ``~input_timeout`` s; then the input is
``none``. Malformed Twists (NaN/inf, or a component beyond ``~max_twist``) are logged
and dropped. In ``external`` mode the end-effector pose arrives as ``geometry_msgs/PoseStamped``
on ``~pose_topic`` (position in the workspace frame, m), and the objects present now as a
``visualization_msgs/MarkerArray`` on ``~objects_topic``: each message is the complete set, a
marker's ``text`` (else ``<ns>_<id>``) names its object and its pose's position is the object's
centre in ``~frame_id`` (:func:`sapomdp.ros.bridge.objects_from_markers`). The goals follow it:
a moved object is planned for where it is, a new one gets prior mass, a vanished one's mass
goes to the rest (docs/moving-goals.md); every goal-set change is logged.

**Outputs** (``~`` = ``/<node name>/``, see :class:`sapomdp.ros.bridge.Topic`): ``~belief``,
``~entropy``, ``~cross_entropy`` (only with ``~true_goal``), ``~goal``, ``~cmd_vel``,
``~ee_pose``, ``~markers``, ``~operator_input``. Every publisher has a ``queue_size``, so
``publish`` only serialises and enqueues; rospy's per-connection threads do the network I/O and
the control loop never waits on a slow subscriber.

**Modes.** ``sim``: the arm is simulated inside the node (``~backend``: ``kinematic``, or the
robosuite Sawyer when that backend is installed). ``external``: the node publishes the assisted
velocity on ``~cmd_vel`` and reads the achieved pose from ``~pose_topic``;
:class:`~sapomdp.ros.external_arm.ExternalArm` waits up to ``~settle`` s after each command for
a fresh pose.

**Parameters**: the private ROS parameters (``~config``, ``~set``, ``~mode``, ...) override the
command line; the list is in :mod:`sapomdp.ros.parameters`.

**Master restarts.** :class:`~sapomdp.ros.watchdog.MasterWatchdog` registers the node's topics
and services again, every ``~master_check_period`` s, with a master that no longer knows it (a
restarted one). The control loop keeps running while the master is away.

**Shutdown.** SIGINT/SIGTERM stop the loop after the current step; the arm is closed and rospy
shut down; the command returns 0.
"""

from __future__ import annotations

import math
import signal
import threading
import time
from collections.abc import Callable, Iterator
from types import FrameType
from typing import TYPE_CHECKING, Any

from sapomdp.autonomy.arm import ArmBackend, ObjectSensingArm
from sapomdp.errors import UserError
from sapomdp.ros._rospy import RosModules, load_ros
from sapomdp.ros.bridge import (
    NO_COMMAND,
    MalformedObjects,
    MalformedTwist,
    MarkerPayload,
    ObjectMarker,
    StepMessages,
    StepState,
    Topic,
    TwistMapping,
    TwistValue,
    Vec3,
    objects_from_markers,
    split_stamp,
    step_messages,
)
from sapomdp.ros.external_arm import ExternalArm
from sapomdp.ros.input_latch import InputLatch
from sapomdp.ros.parameters import Mode, NodeSettings, apply_params
from sapomdp.ros.watchdog import MasterWatchdog, wait_for_master

if TYPE_CHECKING:
    from sapomdp.autonomy.episode import StepObserver
    from sapomdp.autonomy.loop import SharedControlLoop
    from sapomdp.autonomy.run_directory import StepRecord
    from sapomdp.config import SAConfig

#: Makes a step observer for the node's loaded configuration.
ObserverFactory = Callable[["SAConfig"], "StepObserver"]


def _build_loop(config: SAConfig, arm: ArmBackend | None) -> SharedControlLoop:
    """The shared-control loop the node runs, built by :func:`sapomdp.assembly.build` (the
    same model, policy and planner stream as ``sapomdp demo`` for the same seed) on ``arm`` —
    or, when ``arm`` is ``None``, the simulated arm ``config.episode.backend`` names. Building
    the loop resets the arm (an :class:`ExternalArm` waits for its first pose)."""
    from sapomdp.assembly import build

    return build(config, arm=arm).loop()


class SapomdpNode:
    """Owns the loop, the ROS publishers/subscribers and the watchdog. Call :meth:`spin`."""

    def __init__(
        self,
        settings: NodeSettings,
        ros: RosModules | None = None,
        observer_factory: ObserverFactory | None = None,
    ) -> None:
        from sapomdp.config import Space, load

        self.ros = ros if ros is not None else load_ros()
        rospy = self.ros.rospy
        self.stop = threading.Event()
        master_uri = self.ros.rosgraph.get_master_uri(argv=list(settings.ros_argv))
        wait_for_master(self.ros, master_uri, settings.master_wait_s)
        rospy.init_node(settings.node_name, argv=list(settings.ros_argv), disable_signals=True)
        self.settings = settings = apply_params(settings, self._get_private_param)

        overrides = list(settings.overrides)
        if settings.backend is not None:
            overrides.append(f"episode.backend={settings.backend}")
        self.config = config = load(settings.config_path, overrides)
        #: receive every step (e.g. the live run explorer), made for the loaded config
        self.observers = [] if observer_factory is None else [observer_factory(config)]
        self.names = tuple(config.object_names)
        self.positions = tuple(
            (float(o.position[0]), float(o.position[1]), float(o.position[2]))
            for o in config.scene.objects
        )
        if settings.true_goal is not None and settings.true_goal not in self.names:
            raise UserError(
                f"~true_goal {settings.true_goal!r} is not an object; choose one of "
                f"{', '.join(self.names)}"
            )
        self.true_goal = (
            None if settings.true_goal is None else self.names.index(settings.true_goal)
        )
        self.dt = float(config.model.dt)
        self.latch = InputLatch(
            TwistMapping(
                deadband=settings.deadband,
                max_abs=settings.max_twist,
                space_dims=3 if config.scene.space is Space.THREE_D else 2,
                yaw_as_y=settings.yaw_as_y,
            ),
            settings.input_timeout_s,
        )

        gm, sm, vm = self.ros.geometry_msgs, self.ros.std_msgs, self.ros.visualization_msgs

        def pub(topic: Topic, cls: Any, queue_size: int) -> Any:
            return rospy.Publisher(f"~{topic.value}", cls, queue_size=queue_size)

        self.pubs: dict[Topic, Any] = {
            Topic.BELIEF: pub(Topic.BELIEF, sm.Float64MultiArray, 10),
            Topic.ENTROPY: pub(Topic.ENTROPY, sm.Float64, 10),
            Topic.GOAL: pub(Topic.GOAL, gm.PointStamped, 10),
            Topic.COMMAND: pub(Topic.COMMAND, gm.Twist, 1),
            Topic.EE_POSE: pub(Topic.EE_POSE, gm.PoseStamped, 10),
            Topic.MARKERS: pub(Topic.MARKERS, vm.MarkerArray, 1),
            Topic.OPERATOR_INPUT: pub(Topic.OPERATOR_INPUT, sm.String, 10),
        }
        if self.true_goal is not None:
            self.pubs[Topic.CROSS_ENTROPY] = pub(Topic.CROSS_ENTROPY, sm.Float64, 10)

        self._external: ExternalArm | None = None
        if settings.mode is Mode.EXTERNAL:
            settle = self.dt / 2 if settings.settle_s is None else settings.settle_s
            self._external = ExternalArm(self._publish_velocity, self.dt, settle, self.stop)
            rospy.Subscriber(settings.pose_topic, gm.PoseStamped, self._on_pose, queue_size=1)
            rospy.Subscriber(settings.objects_topic, vm.MarkerArray, self._on_objects, queue_size=1)
        rospy.Subscriber(settings.input_topic, gm.Twist, self._on_twist, queue_size=10)
        rospy.Subscriber(
            settings.grasp_topic, sm.Empty, lambda _msg: self.latch.request_grasp(), queue_size=1
        )

        self.watchdog = MasterWatchdog(
            self.ros, master_uri, settings.master_check_period_s, self.stop
        )
        self.loop = _build_loop(config, self._external)
        self.arm: ArmBackend = self.loop.arm
        self.steps = 0
        self.overruns = 0
        #: where each object was last seen (m): the configured positions, then the arm's
        self._object_positions: dict[str, Vec3] = dict(zip(self.names, self.positions, strict=True))
        self._goal_names = self.names
        #: object names of the latest object message, and the steps published when it came
        self._seen_names: tuple[str, ...] | None = None
        self._seen_after_step = 0

    def _report_grasp(self) -> None:
        outcome = self.loop.grasp_result
        if outcome is None:
            return
        lift = "" if outcome.lift_height_m is None else f", lifted {outcome.lift_height_m:.3f} m"
        held = "grasped" if outcome.held else "failed to hold"
        self.ros.rospy.loginfo("sapomdp: %s %s%s; new episode", held, outcome.object_name, lift)

    # -- parameters and callbacks ------------------------------------------------------------

    def _get_private_param(self, name: str) -> Any | None:
        rospy = self.ros.rospy
        key = f"~{name}"
        return rospy.get_param(key) if rospy.has_param(key) else None

    def _on_twist(self, msg: Any) -> None:
        twist = TwistValue(
            (float(msg.linear.x), float(msg.linear.y), float(msg.linear.z)),
            (float(msg.angular.x), float(msg.angular.y), float(msg.angular.z)),
        )
        try:
            self.latch.offer(twist, time.monotonic())
        except MalformedTwist as exc:
            self.ros.rospy.logwarn_throttle(
                2.0, "sapomdp: dropped a malformed Twist (%d so far): %s", self.latch.dropped, exc
            )

    def _on_pose(self, msg: Any) -> None:
        p = msg.pose.position
        position = (float(p.x), float(p.y), float(p.z))
        if not all(math.isfinite(v) for v in position):
            self.ros.rospy.logwarn_throttle(2.0, "sapomdp: dropped a non-finite pose %s", position)
            return
        assert self._external is not None
        self._external.on_pose(position)

    def _on_objects(self, msg: Any) -> None:
        markers = [
            ObjectMarker(
                ns=str(m.ns),
                id=int(m.id),
                action=int(m.action),
                text=str(m.text),
                frame_id=str(m.header.frame_id),
                position=(
                    float(m.pose.position.x),
                    float(m.pose.position.y),
                    float(m.pose.position.z),
                ),
            )
            for m in msg.markers
        ]
        try:
            objects = objects_from_markers(markers, self.settings.frame_id)
        except MalformedObjects as exc:
            self.ros.rospy.logwarn_throttle(2.0, "sapomdp: dropped an object message: %s", exc)
            return
        names = tuple(objects)
        if names != self._seen_names:
            self._seen_names, self._seen_after_step = names, self.steps
        assert self._external is not None
        self._external.on_objects(objects)

    def _publish_velocity(self, velocity: Vec3) -> None:
        msg = self.ros.geometry_msgs.Twist()
        msg.linear.x, msg.linear.y, msg.linear.z = velocity
        self._send(Topic.COMMAND, msg)

    # -- publishing ---------------------------------------------------------------------------

    def _send(self, topic: Topic, msg: Any) -> None:
        try:
            self.pubs[topic].publish(msg)
        except self.ros.rospy.ROSException as exc:
            if not self.stop.is_set():
                self.ros.rospy.logwarn_throttle(
                    5.0, "sapomdp: publishing %s failed: %s", topic, exc
                )

    def _header(self, stamp_s: float, frame_id: str) -> Any:
        header = self.ros.std_msgs.Header()
        sec, nsec = split_stamp(stamp_s)
        header.stamp = self.ros.rospy.Time(sec, nsec)
        header.frame_id = frame_id
        return header

    def _marker(self, m: MarkerPayload, header: Any) -> Any:
        gm, vm, sm = self.ros.geometry_msgs, self.ros.visualization_msgs, self.ros.std_msgs
        marker = vm.Marker()
        marker.header = header
        marker.ns, marker.id, marker.type = m.ns.value, m.id, int(m.shape)
        marker.action = vm.Marker.ADD
        marker.pose.position = gm.Point(*m.position)
        marker.pose.orientation.w = 1.0
        marker.scale = gm.Vector3(*m.scale)
        marker.color = sm.ColorRGBA(*m.rgba)
        marker.text = m.text
        marker.points = [gm.Point(*p) for p in m.points]
        return marker

    def publish_step(self, msgs: StepMessages) -> None:
        """Convert the payloads to rospy messages and enqueue them (never blocks on I/O)."""
        gm, sm, vm = self.ros.geometry_msgs, self.ros.std_msgs, self.ros.visualization_msgs
        header = self._header(msgs.stamp_s, msgs.frame_id)
        n = len(msgs.belief.data)
        belief = sm.Float64MultiArray()
        belief.layout.dim = [sm.MultiArrayDimension(label=msgs.belief.label, size=n, stride=n)]
        belief.layout.data_offset = 0
        belief.data = list(msgs.belief.data)
        self._send(Topic.BELIEF, belief)
        self._send(Topic.ENTROPY, sm.Float64(data=msgs.entropy_bits))
        if msgs.cross_entropy_bits is not None and Topic.CROSS_ENTROPY in self.pubs:
            self._send(Topic.CROSS_ENTROPY, sm.Float64(data=msgs.cross_entropy_bits))
        self._send(Topic.GOAL, gm.PointStamped(header=header, point=gm.Point(*msgs.goal_position)))
        if self._external is None:  # external mode published the command in ExternalArm.apply
            self._publish_velocity(msgs.command_linear)
        pose = gm.PoseStamped(header=header)
        pose.pose.position = gm.Point(*msgs.ee_position)
        pose.pose.orientation.w = 1.0
        self._send(Topic.EE_POSE, pose)
        self._send(
            Topic.MARKERS, vm.MarkerArray(markers=[self._marker(m, header) for m in msgs.markers])
        )
        self._send(Topic.OPERATOR_INPUT, sm.String(data=msgs.operator_input))

    # -- the loop -----------------------------------------------------------------------------

    def _request_stop(self, signum: int, _frame: FrameType | None) -> None:
        self.ros.rospy.loginfo("sapomdp: %s received, stopping", signal.Signals(signum).name)
        self.stop.set()

    def spin(self) -> int:
        """Run the control loop at 1/Δt until shut down (or ``max_steps``); return 0."""
        rospy = self.ros.rospy
        previous = {
            sig: signal.signal(sig, self._request_stop) for sig in (signal.SIGINT, signal.SIGTERM)
        }
        rospy.on_shutdown(self.stop.set)
        self.watchdog.start()
        rospy.loginfo(
            "sapomdp: %s mode, objects %s, Δt %.3f s, operator input on %s",
            self.settings.mode.value,
            ", ".join(self.names),
            self.dt,
            rospy.resolve_name(self.settings.input_topic),
        )
        reached: str | None = None
        grasp_steps: Iterator[StepRecord] | None = None
        next_tick = time.monotonic()
        try:
            while not self.stop.is_set() and not rospy.is_shutdown():
                if grasp_steps is None:
                    record: StepRecord | None = self._decision_step()
                    if self.loop.finished:
                        grasp_steps = self.loop.grasp_records(self.true_goal)
                else:
                    record = next(grasp_steps, None)
                if record is None:  # the grasp is over: report it and start a new episode
                    self._report_grasp()
                    grasp_steps = None
                    self.loop.reset()
                    continue
                self.steps += 1
                self.publish_step(
                    step_messages(self._state(record), self._now(), self.settings.frame_id)
                )
                for observer in self.observers:
                    observer.on_step(record, self.loop)
                if record.grasp_ignored:
                    rospy.loginfo("sapomdp: grasp request ignored: no object within reach")
                if record.reached is not None and record.reached != reached:
                    rospy.loginfo("sapomdp: end effector reached %s", record.reached)
                reached = record.reached
                if self.settings.max_steps and self.steps >= self.settings.max_steps:
                    break
                next_tick += self.dt
                delay = next_tick - time.monotonic()
                if delay < 0:
                    self.overruns += 1
                    rospy.logwarn_throttle(
                        10.0,
                        "sapomdp: control step overran Δt by %.3f s (%d overruns)",
                        -delay,
                        self.overruns,
                    )
                    next_tick = time.monotonic()
                else:
                    self.stop.wait(delay)
        finally:
            self.stop.set()
            self.arm.close()
            for observer in self.observers:
                observer.close()
            self.watchdog.join(timeout=5.0)
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            rospy.signal_shutdown("sapomdp node finished")
        return 0

    def _decision_step(self) -> StepRecord:
        """One step with the operator's grasp request, Twist command, or nothing."""
        if self.latch.take_grasp_request():
            return self.loop.step(self.loop.model.grasp, self.true_goal)
        command = self.latch.current(time.monotonic())
        if command == NO_COMMAND:
            return self.loop.step(0, self.true_goal)
        return self.loop.step_velocity(command, self.true_goal)

    def _now(self) -> float:
        stamp = float(self.ros.rospy.get_rostime().to_sec())
        return stamp if stamp > 0 else time.time()  # /use_sim_time without a /clock yet

    def _state(self, record: Any) -> StepState:
        names = tuple(str(name) for name in record.belief)
        if isinstance(self.arm, ObjectSensingArm):
            seen = self.arm.scene_objects_ws() or {}
            for name, p in seen.items():
                self._object_positions[name] = (float(p[0]), float(p[1]), float(p[2]))
        if names != self._goal_names:
            self.ros.rospy.loginfo(
                "sapomdp: goals now %s at step %d (the object set on the topic changed after "
                "step %d)",
                ", ".join(names),
                self.steps,
                self._seen_after_step,
            )
            self._goal_names = names
        return StepState(
            t=int(record.t),
            time_s=float(record.time_s),
            ee_position=record.ee_position,
            operator_input=record.operator_input,
            robot_action=record.robot_action,
            command_m=record.command,
            dt=self.dt,
            goal_names=names,
            goal_positions=tuple(self._object_positions[name] for name in names),
            probs=tuple(float(record.belief[name]) for name in names),
            entropy_bits=float(record.entropy_bits),
            cross_entropy_bits=record.cross_entropy_bits,
        )


def run_node(
    settings: NodeSettings,
    observer_factory: ObserverFactory | None = None,
) -> int:
    """Start the node and spin until shutdown; ``~config`` (a TOML path or a scenario name,
    default the paper's) is read by :func:`sapomdp.config.load`; ``observer_factory`` makes,
    for the loaded config, an observer of every step. Raises UserError for bad configuration."""
    ros = load_ros()
    try:
        node = SapomdpNode(settings, ros, observer_factory)
    except BaseException:
        ros.rospy.signal_shutdown("sapomdp node failed to start")
        raise
    return node.spin()
