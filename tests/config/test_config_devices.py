"""``[teleop.gamepad]`` and ``[teleop.spacemouse]``: defaults in paper.toml, one-line errors
naming the key, the value and what is allowed."""

from __future__ import annotations

import pytest

from sapomdp.config import (
    ControllerAxis,
    ControllerButton,
    SpaceMouseAxis,
    load,
)
from sapomdp.errors import UserError
from sapomdp.resources import paper_config


def test_paper_toml_holds_the_device_defaults() -> None:
    config = load(paper_config())
    assert config.teleop.gamepad.axis_x is ControllerAxis.LEFTY
    assert config.teleop.gamepad.button_grasp is ControllerButton.A
    assert config.teleop.spacemouse.axis_x is SpaceMouseAxis.Y
    assert config.teleop.spacemouse.button_reset == -1


BAD = [
    ("teleop.gamepad={deadband=1.0}", "teleop.gamepad.deadband = 1.0 must be in [0, 1)"),
    ("teleop.spacemouse={deadband=-0.1}", "teleop.spacemouse.deadband = -0.1 must be in [0, 1)"),
    ("teleop.gamepad={max_speed_mps=0}", "teleop.gamepad.max_speed_mps = 0.0 must be in (0, 10.0]"),
    ('teleop.gamepad={axis_x="wheel"}', "teleop.gamepad.axis_x = 'wheel' is not one of 'leftx'"),
    ('teleop.gamepad={button_grasp="z"}', "teleop.gamepad.button_grasp = 'z' is not one of 'a'"),
    ('teleop.gamepad={axis_y="lefty"}', "teleop.gamepad.axis_y = 'lefty' is already axis_x"),
    (
        'teleop.gamepad={button_quit="a"}',
        "teleop.gamepad.button_quit = 'a' is already button_grasp",
    ),
    ('teleop.spacemouse={axis_z="x"}', "teleop.spacemouse.axis_z = 'x' is already axis_y"),
    (
        "teleop.spacemouse={button_reset=0}",
        "teleop.spacemouse.button_reset = 0 is already button_grasp",
    ),
    (
        "teleop.spacemouse={button_grasp=40}",
        "teleop.spacemouse.button_grasp = 40 must be in [-1, 31]",
    ),
    ("teleop.gamepad={invert_x=1}", "teleop.gamepad.invert_x = 1 must be true or false"),
]


@pytest.mark.parametrize(("override", "message"), BAD)
def test_bad_device_settings_are_one_line_errors(override: str, message: str) -> None:
    with pytest.raises(UserError) as err:
        load(None, [override])
    assert str(err.value).startswith(message) and "\n" not in str(err.value)


def test_two_unbound_spacemouse_buttons_are_fine() -> None:
    config = load(None, ["teleop.spacemouse={button_assistance=-1}"])
    assert config.teleop.spacemouse.button_assistance == config.teleop.spacemouse.button_reset
