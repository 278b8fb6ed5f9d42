"""Private ROS parameters override the command-line settings, and bad values are user errors."""

from __future__ import annotations

from typing import Any

import pytest

from sapomdp.errors import UserError
from sapomdp.ros.parameters import Mode, NodeSettings, apply_params


def _apply(params: dict[str, Any], settings: NodeSettings | None = None) -> NodeSettings:
    return apply_params(settings or NodeSettings(overrides=("episode.seed=1",)), params.get)


def test_unset_parameters_keep_the_command_line() -> None:
    settings = NodeSettings(input_topic="/teleop", max_steps=5)
    assert _apply({}, settings) == settings


def test_set_parameters_take_precedence() -> None:
    s = _apply(
        {
            "config": "x.toml",
            "set": "planner.kind=blend; episode.seed=2",
            "mode": "external",
            "pose_topic": "/arm/pose",
            "objects_topic": "/perception/objects",
            "deadband": 0.1,
            "input_timeout": "0.5",
            "settle": 0,
            "yaw_as_y": "false",
            "max_steps": 20,
        }
    )
    assert s.config_path == "x.toml"
    assert s.overrides == ("episode.seed=1", "planner.kind=blend", "episode.seed=2")
    assert s.mode is Mode.EXTERNAL
    assert s.pose_topic == "/arm/pose"
    assert s.objects_topic == "/perception/objects"
    assert (s.deadband, s.input_timeout_s, s.settle_s) == (0.1, 0.5, 0.0)
    assert s.yaw_as_y is False
    assert s.max_steps == 20
    assert _apply({"set": ["a.b=1", "c.d=2"]}).overrides == ("episode.seed=1", "a.b=1", "c.d=2")


@pytest.mark.parametrize(
    ("params", "needle"),
    [
        ({"mode": "remote"}, "~mode must be one of sim, external"),
        ({"deadband": -1}, "~deadband must be a finite number"),
        ({"max_twist": "fast"}, "~max_twist must be a number"),
        ({"settle": float("nan")}, "~settle must be a finite number"),
        ({"yaw_as_y": "maybe"}, "~yaw_as_y must be true or false"),
        ({"max_steps": True}, "~max_steps must be a non-negative integer"),
        ({"max_steps": -3}, "~max_steps must be a non-negative integer"),
        ({"set": [1, 2]}, "~set must be a list"),
    ],
)
def test_bad_values_are_user_errors(params: dict[str, Any], needle: str) -> None:
    with pytest.raises(UserError, match=needle):
        _apply(params)
