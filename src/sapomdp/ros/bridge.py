"""Transport-independent ROS bridge: operator input from Twists, the objects of external mode's
object topic from MarkerArrays (:func:`objects_from_markers`), and per-step message payloads.

Nothing here imports a ROS client library. The rospy node (:mod:`sapomdp.ros.node`) and the bag
writer (:mod:`sapomdp.ros.bag`) both turn a :class:`StepState` into :class:`StepMessages` with
:func:`step_messages` and only convert the plain payloads into their library's message classes,
so the node's topics and a bag's topics carry identical layouts.

**ROS 2.** An ``rclpy`` front would reuse this module unchanged. What changes there: node
creation and parameters (``declare_parameter`` instead of ``~private`` params), QoS profiles
instead of ``queue_size`` (use *keep last 1*, *best effort* for the belief/markers, *reliable*
for the command), ``builtin_interfaces/Time`` stamps from ``node.get_clock()``, ``Header`` has no
``seq``, and there is no master, so :mod:`sapomdp.ros.node`'s master watchdog is not needed (DDS
discovery re-finds peers by itself). The topic names and payload layouts stay as documented here.

Frames and units: every position is in the SAPOMDP workspace frame (``frame_id`` default
:data:`DEFAULT_FRAME_ID`), in metres; velocities are in m/s; entropies in bits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum, StrEnum

#: The operator inputs a step records, indexed as the 3D shared-control loop expects (2D uses the
#: first five; a Twist's command is recorded as its nearest key); the grasp request comes on its
#: own topic.
OPERATOR_INPUTS: tuple[str, ...] = ("none", "+x", "-x", "+y", "-y", "+z", "-z")

#: Every input name a recorded step may hold (the Twist inputs and the grasp request).
RECORDED_INPUTS: tuple[str, ...] = (*OPERATOR_INPUTS, "grasp")

#: Default node name; the node's private topics live under ``/<node name>/``.
DEFAULT_NODE_NAME = "sapomdp"

#: Default ``frame_id`` of every stamped message and marker (the workspace frame).
DEFAULT_FRAME_ID = "sapomdp_workspace"

#: Separator of object names in the belief array's dimension label.
BELIEF_LABEL_SEPARATOR = ","

Vec3 = tuple[float, float, float]
RGBA = tuple[float, float, float, float]


class MalformedTwist(ValueError):
    """A Twist with a non-finite or implausibly large component; the caller drops it."""


class Topic(StrEnum):
    """The node's output topics, relative to its private namespace (``~``).

    A bag written by :mod:`sapomdp.ros.bag` uses ``/<node name>/<value>`` (see :func:`topic_name`).
    """

    BELIEF = "belief"  #: std_msgs/Float64MultiArray, see :func:`belief_layout_label`
    ENTROPY = "entropy"  #: std_msgs/Float64, bits
    CROSS_ENTROPY = "cross_entropy"  #: std_msgs/Float64, bits; only when the true goal is known
    GOAL = "goal"  #: geometry_msgs/PointStamped, most likely goal's object position, m
    COMMAND = "cmd_vel"  #: geometry_msgs/Twist, assisted end-effector velocity, m/s
    EE_POSE = "ee_pose"  #: geometry_msgs/PoseStamped, achieved end-effector pose, m
    MARKERS = "markers"  #: visualization_msgs/MarkerArray, for RViz
    OPERATOR_INPUT = "operator_input"  #: std_msgs/String, the input (a command: its nearest key)


#: ROS 1 message type of each output topic (``package/Type``).
TOPIC_TYPES: dict[Topic, str] = {
    Topic.BELIEF: "std_msgs/Float64MultiArray",
    Topic.ENTROPY: "std_msgs/Float64",
    Topic.CROSS_ENTROPY: "std_msgs/Float64",
    Topic.GOAL: "geometry_msgs/PointStamped",
    Topic.COMMAND: "geometry_msgs/Twist",
    Topic.EE_POSE: "geometry_msgs/PoseStamped",
    Topic.MARKERS: "visualization_msgs/MarkerArray",
    Topic.OPERATOR_INPUT: "std_msgs/String",
}


def topic_name(topic: Topic, node_name: str = DEFAULT_NODE_NAME) -> str:
    """The absolute topic name a node called ``node_name`` (in the root namespace) uses."""
    return f"/{node_name.strip('/')}/{topic.value}"


# --------------------------------------------------------------------------------------------
# Operator input from a Twist


@dataclass(frozen=True)
class TwistValue:
    """A Twist as plain numbers: ``linear`` in m/s and ``angular`` in rad/s (x, y, z)."""

    linear: Vec3
    angular: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class TwistMapping:
    """How a Twist becomes the operator's continuous command.

    The rule (:func:`twist_to_velocity`): reject the Twist if any of its six components is
    NaN/inf or larger in magnitude than ``max_abs``; otherwise the command is its linear
    velocity (z dropped in 2D), or none if that vector's length is at or below ``deadband``.
    If there is no linear command and ``yaw_as_y`` is set, ``angular.z`` above the deadband is
    taken as a ``y`` velocity (1 m/s per rad/s; teleop_twist_keyboard's ``j``/``l`` turn keys:
    turning left is ``+y`` in a frame whose x is forward). The loop scores the command's
    direction with the continuous likelihood, so a diagonal Twist is diagonal evidence
    (:meth:`~sapomdp.autonomy.loop.SharedControlLoop.step_velocity`).

    With teleop_twist_keyboard (default speed 0.5 m/s, turn 1.0 rad/s): ``i``/``,`` → ``±x``,
    ``J``/``L`` (holonomic, with shift) or ``j``/``l`` → ``±y``, ``t``/``b`` → ``±z``, ``u``,
    ``o``, ``m``, ``.`` → the diagonals, ``k`` → none; every one is beyond the full speed
    ``step_size/Δt`` (0.1 m/s), so the arm moves ``step_size`` per step.

    Args:
        deadband: commands this short or shorter are "no input" (m/s, or rad/s for
            ``yaw_as_y``).
        max_abs: larger magnitudes are malformed and dropped (m/s or rad/s).
        space_dims: 2 (x, y only) or 3.
        yaw_as_y: map ``angular.z`` to ``y`` when there is no linear command.
    """

    deadband: float = 0.05
    max_abs: float = 10.0
    space_dims: int = 3
    yaw_as_y: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.deadband) and self.deadband >= 0.0):
            raise ValueError(f"deadband must be a finite non-negative speed, got {self.deadband}")
        if not (math.isfinite(self.max_abs) and self.max_abs > self.deadband):
            raise ValueError(f"max_abs must be finite and above the deadband, got {self.max_abs}")
        if self.space_dims not in (2, 3):
            raise ValueError(f"space_dims must be 2 or 3, got {self.space_dims}")


#: The command of a Twist that asks for nothing, m/s.
NO_COMMAND: Vec3 = (0.0, 0.0, 0.0)


def twist_to_velocity(twist: TwistValue, mapping: TwistMapping) -> Vec3:
    """The operator's command (m/s, workspace frame) a Twist gives; :data:`NO_COMMAND` for
    none.

    Raises:
        MalformedTwist: a component is NaN/inf or exceeds ``mapping.max_abs``.
    """
    components = (*twist.linear, *twist.angular)
    if len(components) != 6:
        raise MalformedTwist(f"a Twist has 3 linear and 3 angular components, got {components}")
    for value in components:
        if not math.isfinite(value):
            raise MalformedTwist(f"non-finite Twist component in {components}")
        if abs(value) > mapping.max_abs:
            raise MalformedTwist(
                f"Twist component {value} exceeds the plausible limit ±{mapping.max_abs}"
            )
    x, y, z = twist.linear
    if mapping.space_dims == 2:
        z = 0.0
    if math.sqrt(x * x + y * y + z * z) > mapping.deadband:
        return (float(x), float(y), float(z))
    yaw = twist.angular[2]
    if mapping.yaw_as_y and abs(yaw) > mapping.deadband:
        return (0.0, float(yaw), 0.0)
    return NO_COMMAND


# --------------------------------------------------------------------------------------------
# Per-step state and payloads


@dataclass(frozen=True)
class StepState:
    """One control step of the shared-control loop, as the ROS front publishes it.

    Attributes:
        t: step index.
        time_s: time of the step since the episode started, s.
        ee_position: achieved end-effector position after the step (m, workspace frame).
        operator_input: the discrete input used (an entry of :data:`RECORDED_INPUTS`).
        robot_action: the planner's action name (``stay``, ``+x``, …).
        command_m: the assisted displacement commanded this step (m, workspace frame).
        dt: control period, s (the command velocity is ``command_m / dt``).
        goal_names: object names, in belief order.
        goal_positions: object positions (m, workspace frame), same order.
        probs: belief over the goals, same order.
        entropy_bits: belief entropy, bits.
        cross_entropy_bits: ``-log₂ b(true goal)`` in bits, or None when the true goal is unknown.
    """

    t: int
    time_s: float
    ee_position: Vec3
    operator_input: str
    robot_action: str
    command_m: Vec3
    dt: float
    goal_names: tuple[str, ...]
    goal_positions: tuple[Vec3, ...]
    probs: tuple[float, ...]
    entropy_bits: float
    cross_entropy_bits: float | None

    def __post_init__(self) -> None:
        n = len(self.goal_names)
        if n == 0 or len(self.goal_positions) != n or len(self.probs) != n:
            raise ValueError(
                f"{n} goal names, {len(self.goal_positions)} positions and {len(self.probs)} "
                "probabilities: they must be equally many and at least one"
            )
        if not (math.isfinite(self.dt) and self.dt > 0):
            raise ValueError(f"dt must be a positive number of seconds, got {self.dt}")

    @property
    def most_likely(self) -> int:
        """Index of the most probable goal (the first on ties)."""
        return max(range(len(self.probs)), key=lambda i: (self.probs[i], -i))


@dataclass(frozen=True)
class BeliefArray:
    """A ``std_msgs/Float64MultiArray``: one dimension, ``label`` = the object names joined by
    :data:`BELIEF_LABEL_SEPARATOR` (e.g. ``"bowl,spoon,lemon"``), ``size = stride = n``,
    ``data_offset = 0``, ``data`` = the probabilities in that order."""

    label: str
    data: tuple[float, ...]


class MarkerShape(IntEnum):
    """``visualization_msgs/Marker`` types this bridge uses (values are the message constants)."""

    ARROW = 0
    SPHERE = 2
    TEXT_VIEW_FACING = 9


class MarkerNamespace(StrEnum):
    """Marker namespaces; ids are stable within each (objects: the belief index)."""

    OBJECTS = "objects"
    LABELS = "labels"
    END_EFFECTOR = "end_effector"
    COMMAND = "command"


@dataclass(frozen=True)
class MarkerPayload:
    """One ``visualization_msgs/Marker`` (action ADD, identity orientation, lifetime 0).

    ``position`` is the marker pose (m); ``points`` (ARROW only) the tail and head (m);
    ``scale`` follows the Marker conventions (sphere: diameters; arrow with points: shaft
    diameter, head diameter, head length; text: ``z`` = text height), m.
    """

    ns: MarkerNamespace
    id: int
    shape: MarkerShape
    position: Vec3
    scale: Vec3
    rgba: RGBA
    text: str = ""
    points: tuple[Vec3, ...] = ()


@dataclass(frozen=True)
class StepMessages:
    """Everything published for one step. ``stamp_s`` is the header time (s, the caller's clock),
    ``frame_id`` the frame of every stamped message and marker."""

    stamp_s: float
    frame_id: str
    belief: BeliefArray
    entropy_bits: float
    cross_entropy_bits: float | None
    goal_position: Vec3
    command_linear: Vec3
    ee_position: Vec3
    operator_input: str
    markers: tuple[MarkerPayload, ...]


def belief_layout_label(names: Sequence[str]) -> str:
    """The belief array's dimension label: names joined by :data:`BELIEF_LABEL_SEPARATOR`.

    Raises:
        ValueError: a name is empty or contains the separator (the label could not be split).
    """
    for name in names:
        if not name or BELIEF_LABEL_SEPARATOR in name:
            raise ValueError(
                f"object name {name!r} cannot be put in the belief label: it must be non-empty "
                f"and must not contain {BELIEF_LABEL_SEPARATOR!r}"
            )
    return BELIEF_LABEL_SEPARATOR.join(names)


def parse_belief_label(label: str) -> tuple[str, ...]:
    """Inverse of :func:`belief_layout_label`."""
    return tuple(label.split(BELIEF_LABEL_SEPARATOR))


_GREY: RGBA = (0.6, 0.6, 0.6, 0.35)
_GREEN: RGBA = (0.1, 0.85, 0.2, 1.0)

#: Object sphere diameter at belief 0 and 1 (m); linear in between.
OBJECT_DIAMETER_RANGE_M: tuple[float, float] = (0.03, 0.10)
#: The command arrow shows the commanded velocity times this duration (s).
COMMAND_ARROW_SECONDS = 1.0


def belief_tint(p: float) -> RGBA:
    """Object colour for belief ``p``: grey and translucent at 0, opaque green at 1."""
    q = min(1.0, max(0.0, p))
    return (
        _GREY[0] + q * (_GREEN[0] - _GREY[0]),
        _GREY[1] + q * (_GREEN[1] - _GREY[1]),
        _GREY[2] + q * (_GREEN[2] - _GREY[2]),
        _GREY[3] + q * (_GREEN[3] - _GREY[3]),
    )


def _markers(state: StepState, velocity: Vec3) -> tuple[MarkerPayload, ...]:
    lo, hi = OBJECT_DIAMETER_RANGE_M
    markers: list[MarkerPayload] = []
    for i, (name, pos, p) in enumerate(
        zip(state.goal_names, state.goal_positions, state.probs, strict=True)
    ):
        d = lo + (hi - lo) * min(1.0, max(0.0, p))
        markers.append(
            MarkerPayload(
                MarkerNamespace.OBJECTS, i, MarkerShape.SPHERE, pos, (d, d, d), belief_tint(p)
            )
        )
        markers.append(
            MarkerPayload(
                MarkerNamespace.LABELS,
                i,
                MarkerShape.TEXT_VIEW_FACING,
                (pos[0], pos[1], pos[2] + hi),
                (0.0, 0.0, 0.03),
                (1.0, 1.0, 1.0, 1.0),
                text=f"{name} {p:.2f}",
            )
        )
    ee = state.ee_position
    markers.append(
        MarkerPayload(
            MarkerNamespace.END_EFFECTOR,
            0,
            MarkerShape.SPHERE,
            ee,
            (0.03, 0.03, 0.03),
            (0.2, 0.4, 1.0, 1.0),
        )
    )
    head = tuple(e + COMMAND_ARROW_SECONDS * v for e, v in zip(ee, velocity, strict=True))
    markers.append(
        MarkerPayload(
            MarkerNamespace.COMMAND,
            0,
            MarkerShape.ARROW,
            (0.0, 0.0, 0.0),
            (0.01, 0.02, 0.02),
            (1.0, 0.6, 0.0, 1.0),
            points=(ee, (head[0], head[1], head[2])),
        )
    )
    return tuple(markers)


def step_messages(
    state: StepState, stamp_s: float, frame_id: str = DEFAULT_FRAME_ID
) -> StepMessages:
    """The payloads to publish for ``state``, stamped ``stamp_s`` (s) in ``frame_id``."""
    velocity = (
        state.command_m[0] / state.dt,
        state.command_m[1] / state.dt,
        state.command_m[2] / state.dt,
    )
    return StepMessages(
        stamp_s=stamp_s,
        frame_id=frame_id,
        belief=BeliefArray(belief_layout_label(state.goal_names), tuple(state.probs)),
        entropy_bits=state.entropy_bits,
        cross_entropy_bits=state.cross_entropy_bits,
        goal_position=state.goal_positions[state.most_likely],
        command_linear=velocity,
        ee_position=state.ee_position,
        operator_input=state.operator_input,
        markers=_markers(state, velocity),
    )


def split_stamp(stamp_s: float) -> tuple[int, int]:
    """``(sec, nsec)`` of a non-negative time in seconds, as ROS headers store it."""
    if not (math.isfinite(stamp_s) and stamp_s >= 0):
        raise ValueError(f"a ROS time must be finite and non-negative, got {stamp_s}")
    total_ns = round(stamp_s * 1e9)
    return total_ns // 1_000_000_000, total_ns % 1_000_000_000


# --------------------------------------------------------------------------------------------
# Objects from a MarkerArray (external mode's object topic)


class MalformedObjects(ValueError):
    """An object message the node cannot use (wrong frame, non-finite position, bad or
    duplicate name); the caller drops the whole message."""


class MarkerAction(IntEnum):
    """``visualization_msgs/Marker`` actions (``MODIFY`` is the same value as ``ADD``)."""

    ADD = 0
    DELETE = 2
    DELETEALL = 3


@dataclass(frozen=True)
class ObjectMarker:
    """One ``visualization_msgs/Marker`` of the object topic as plain values: ``position`` is
    the marker pose's position (the object's centre, m, in ``frame_id``)."""

    ns: str
    id: int
    action: int
    text: str
    frame_id: str
    position: Vec3


def object_name(marker: ObjectMarker) -> str:
    """The object a marker names: its ``text``, or ``<ns>_<id>`` when the text is empty."""
    return marker.text.strip() or f"{marker.ns}_{marker.id}"


def objects_from_markers(markers: Sequence[ObjectMarker], frame_id: str) -> dict[str, Vec3]:
    """The objects a ``visualization_msgs/MarkerArray`` on the object topic reports: object
    name → position (m, workspace frame), in the message's order.

    A message is the complete set of objects present now: every ``ADD``/``MODIFY`` marker is
    an object (named by :func:`object_name`), a ``DELETE`` marker is none, a ``DELETEALL``
    drops the markers before it (RViz's convention). An empty set means "nothing seen" and
    changes no goal (:mod:`sapomdp.autonomy.goal_set`).

    Raises:
        MalformedObjects: a marker in another frame than ``frame_id``, with a non-finite
            position, an unknown action, a name that is empty or holds
            :data:`BELIEF_LABEL_SEPARATOR`, or two markers of one name.
    """
    objects: dict[str, Vec3] = {}
    for marker in markers:
        if marker.action == MarkerAction.DELETEALL:
            objects.clear()
            continue
        if marker.action == MarkerAction.DELETE:
            continue
        if marker.action != MarkerAction.ADD:
            raise MalformedObjects(
                f"marker {marker.ns}/{marker.id}: action {marker.action} is not ADD (0), "
                "DELETE (2) or DELETEALL (3)"
            )
        name = object_name(marker)
        if marker.frame_id != frame_id:
            raise MalformedObjects(
                f"object {name!r} is in frame {marker.frame_id!r}; the node's frame is "
                f"{frame_id!r} (no TF lookups: publish object poses in the workspace frame)"
            )
        if not all(math.isfinite(v) for v in marker.position):
            raise MalformedObjects(f"object {name!r}: position {marker.position} is not finite")
        if BELIEF_LABEL_SEPARATOR in name:
            raise MalformedObjects(
                f"object name {name!r} must not contain {BELIEF_LABEL_SEPARATOR!r}"
            )
        if name in objects:
            raise MalformedObjects(f"two markers name the object {name!r}")
        p = marker.position
        objects[name] = (float(p[0]), float(p[1]), float(p[2]))
    return objects
