"""The node's settings: command-line values with the node's private ROS parameters on top.

Parameters (private; each overrides the command-line value): ``~config`` (TOML path), ``~set``
(a list of ``section.key=value`` strings, or one string with ``;`` between them, applied after
``--set``), ``~mode``, ``~backend``, ``~input_topic``, ``~grasp_topic``, ``~pose_topic``,
``~objects_topic``, ``~true_goal``,
``~frame_id``, ``~deadband`` (m/s), ``~max_twist`` (m/s), ``~yaw_as_y``, ``~input_timeout`` (s),
``~settle`` (s), ``~max_steps`` (0 = run until shut down), ``~master_check_period`` (s).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from enum import StrEnum
from typing import Any

from sapomdp.errors import UserError
from sapomdp.ros.bridge import DEFAULT_FRAME_ID, DEFAULT_NODE_NAME


class Mode(StrEnum):
    """Where the arm lives."""

    SIM = "sim"  #: simulated inside the node
    EXTERNAL = "external"  #: a real or separately simulated arm, over topics


@dataclass(frozen=True)
class NodeSettings:
    """Everything the node is configured with (command line, then ROS params on top).

    Units: ``deadband``/``max_twist`` m/s (rad/s for yaw); every ``*_s`` field in seconds.
    """

    config_path: str | None = None
    overrides: tuple[str, ...] = ()
    mode: Mode = Mode.SIM
    backend: str | None = None
    input_topic: str = "/cmd_vel"
    grasp_topic: str = "~grasp"  #: std_msgs/Empty: the operator asks for the grasp
    pose_topic: str = "~ee_pose_in"
    #: external mode: visualization_msgs/MarkerArray, the objects present now
    #: (:func:`sapomdp.ros.bridge.objects_from_markers`; docs/moving-goals.md)
    objects_topic: str = "~objects_in"
    true_goal: str | None = None
    frame_id: str = DEFAULT_FRAME_ID
    deadband: float = 0.05
    max_twist: float = 10.0
    yaw_as_y: bool = True
    input_timeout_s: float = 0.3
    settle_s: float | None = None  #: external mode; None = half the control period
    max_steps: int = 0
    master_check_period_s: float = 1.0
    master_wait_s: float = 10.0  #: at start-up, wait this long for a master, then give up
    node_name: str = DEFAULT_NODE_NAME
    ros_argv: tuple[str, ...] = field(default=())


def _as_bool(name: str, value: Any) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.lower() in ("true", "false", "1", "0"):
        return value.lower() in ("true", "1")
    raise UserError(f"parameter ~{name} must be true or false, got {value!r}")


def _as_float(name: str, value: Any, minimum: float = 0.0) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise UserError(f"parameter ~{name} must be a number, got {value!r}") from None
    if not math.isfinite(number) or number < minimum:
        raise UserError(f"parameter ~{name} must be a finite number ≥ {minimum}, got {value!r}")
    return number


def _as_overrides(value: Any) -> tuple[str, ...]:
    if isinstance(value, str):
        return tuple(s.strip() for s in value.split(";") if s.strip())
    if isinstance(value, list | tuple) and all(isinstance(v, str) for v in value):
        return tuple(value)
    raise UserError(
        f"parameter ~set must be a list of 'section.key=value' strings or one string with ';' "
        f"between them, got {value!r}"
    )


def apply_params(settings: NodeSettings, get_param: Callable[[str], Any | None]) -> NodeSettings:
    """``settings`` with every private parameter that is set taking precedence.

    ``get_param(name)`` returns the value of ``~name`` or ``None`` when it is not set.
    """
    changes: dict[str, Any] = {}
    if (v := get_param("config")) is not None:
        changes["config_path"] = str(v)
    if (v := get_param("set")) is not None:
        changes["overrides"] = settings.overrides + _as_overrides(v)
    if (v := get_param("mode")) is not None:
        try:
            changes["mode"] = Mode(str(v))
        except ValueError:
            choices = ", ".join(m.value for m in Mode)
            raise UserError(f"parameter ~mode must be one of {choices}, got {v!r}") from None
    for key in (
        "backend",
        "input_topic",
        "grasp_topic",
        "pose_topic",
        "objects_topic",
        "true_goal",
        "frame_id",
    ):
        if (v := get_param(key)) is not None:
            changes[key] = str(v)
    for key, attr in (
        ("deadband", "deadband"),
        ("max_twist", "max_twist"),
        ("input_timeout", "input_timeout_s"),
        ("settle", "settle_s"),
        ("master_check_period", "master_check_period_s"),
    ):
        if (v := get_param(key)) is not None:
            changes[attr] = _as_float(key, v)
    if (v := get_param("yaw_as_y")) is not None:
        changes["yaw_as_y"] = _as_bool("yaw_as_y", v)
    if (v := get_param("max_steps")) is not None:
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise UserError(f"parameter ~max_steps must be a non-negative integer, got {v!r}")
        changes["max_steps"] = v
    return replace(settings, **changes)
