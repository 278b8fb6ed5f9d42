"""The ``[teleop]`` section: the terminal's keys, the SDL gamepad's and the SpaceMouse's mappings.

Each device is a frozen section (``[teleop.terminal_keys]``, ``[teleop.gamepad]``,
``[teleop.spacemouse]``) that checks its own keys: bounds, and that no axis, button or key
serves two actions.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum, StrEnum
from typing import Any, ClassVar

from sapomdp.config.settings import Section, require, setting

#: Fastest device command, m/s (the loop moves at most ``step_size`` per Δt anyway).
MAX_DEVICE_SPEED_MPS = 10.0
#: pyspacemouse reports at most this many buttons.
MAX_SPACEMOUSE_BUTTONS = 32


def _fields(section: Any, prefix: str) -> dict[str, Any]:
    """The fields of a config dataclass whose names start with ``prefix``, by name."""
    return {
        f.name: getattr(section, f.name)
        for f in dataclasses.fields(section)
        if f.name.startswith(prefix)
    }


def _require_distinct(
    where: str, mapping: Mapping[str, Any], kind: str, unbound: object = None
) -> None:
    """Each value of ``mapping`` (other than ``unbound``) belongs to one name only."""
    for name, value in mapping.items():
        first = next(n for n, v in mapping.items() if v == value)
        shown = value.value if isinstance(value, Enum) else value
        require(
            value == unbound or first == name,
            f"{where}.{name} = {shown!r} is already {first}; every {kind} needs its own",
        )


def _key(default: str, action: str) -> Any:
    return setting(default, doc=f'The key that {action}: one printable character (" " is Space).')


@dataclass(frozen=True)
class TerminalKeys(Section):
    """The keys of ``sapomdp teleop --input terminal``, one character each (``" "`` = Space);
    +x is away from the robot, +y its left, +z up."""

    KEY: ClassVar[str] = "teleop.terminal_keys"

    plus_x: str = _key("w", "moves +x (away from the robot)")
    minus_x: str = _key("s", "moves −x (toward the robot)")
    plus_y: str = _key("a", "moves +y (the robot's left)")
    minus_y: str = _key("d", "moves −y (the robot's right)")
    plus_z: str = _key("r", "moves up, +z")
    minus_z: str = _key("f", "moves down, −z")
    grasp: str = _key("g", "grasps")
    assistance: str = _key(" ", "toggles the robot's assistance")
    reset: str = _key("x", "starts the episode again")
    help: str = _key("h", "shows the controls")
    quit: str = _key("q", "ends the session")

    def check(self) -> None:
        keys = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        for name, key in keys.items():
            require(
                len(key) == 1 and key.isprintable(),
                f"{self.key(name)} = {key!r} must be one printable character",
            )
        for name, key in keys.items():
            first = next(n for n, k in keys.items() if k == key)
            require(
                first == name,
                f"{self.key(name)} = {key!r} is already the key of {first}; "
                "every action needs its own key",
            )


class ControllerAxis(StrEnum):
    """An SDL game-controller axis (SDL's mapping names; sticks −1…1, triggers 0…1)."""

    LEFTX = "leftx"
    LEFTY = "lefty"
    RIGHTX = "rightx"
    RIGHTY = "righty"
    LEFTTRIGGER = "lefttrigger"
    RIGHTTRIGGER = "righttrigger"


class ControllerButton(StrEnum):
    """An SDL game-controller button (SDL's mapping names; ``a`` is the bottom face button)."""

    A = "a"
    B = "b"
    X = "x"
    Y = "y"
    BACK = "back"
    GUIDE = "guide"
    START = "start"
    LEFTSTICK = "leftstick"
    RIGHTSTICK = "rightstick"
    LEFTSHOULDER = "leftshoulder"
    RIGHTSHOULDER = "rightshoulder"
    DPUP = "dpup"
    DPDOWN = "dpdown"
    DPLEFT = "dpleft"
    DPRIGHT = "dpright"


_SPEED = f"(0, {MAX_DEVICE_SPEED_MPS}]"


@dataclass(frozen=True)
class GamepadConfig(Section):
    """``sapomdp teleop --input gamepad`` (pygame's SDL2 game-controller API). Stick up is
    +x (away from the robot) and stick left +y (the robot's left), as on the keypad."""

    KEY: ClassVar[str] = "teleop.gamepad"

    deadband: float = setting(
        0.15, doc="Share of full deflection read as rest (radial on the stick).", bounds="[0, 1)"
    )
    max_speed_mps: float = setting(
        0.1,
        doc="The command at full deflection (the loop moves at most model.step_size per Δt).",
        unit="m/s",
        bounds=_SPEED,
    )
    axis_x: ControllerAxis = setting(ControllerAxis.LEFTY, doc="The axis that moves along x.")
    invert_x: bool = setting(True, doc="Negate axis_x (SDL reports stick up as negative).")
    axis_y: ControllerAxis = setting(ControllerAxis.LEFTX, doc="The axis that moves along y.")
    invert_y: bool = setting(True, doc="Negate axis_y (SDL reports stick right as positive).")
    axis_plus_z: ControllerAxis = setting(
        ControllerAxis.RIGHTTRIGGER, doc="The axis (a trigger) that moves up, +z."
    )
    axis_minus_z: ControllerAxis = setting(
        ControllerAxis.LEFTTRIGGER, doc="The axis (a trigger) that moves down, −z."
    )
    button_grasp: ControllerButton = setting(ControllerButton.A, doc="The button that grasps.")
    button_assistance: ControllerButton = setting(
        ControllerButton.X, doc="The button that toggles the robot's assistance."
    )
    button_reset: ControllerButton = setting(
        ControllerButton.B, doc="The button that starts the episode again."
    )
    button_help: ControllerButton = setting(
        ControllerButton.BACK, doc="The button that shows the controls."
    )
    button_quit: ControllerButton = setting(
        ControllerButton.START, doc="The button that ends the session."
    )

    def check(self) -> None:
        _require_distinct(self.KEY, _fields(self, "axis_"), "axis")
        _require_distinct(self.KEY, _fields(self, "button_"), "button")


class SpaceMouseAxis(StrEnum):
    """A translation axis of pyspacemouse's state (x right, y forward, z up; −1…1)."""

    X = "x"
    Y = "y"
    Z = "z"


_BUTTON = f"[-1, {MAX_SPACEMOUSE_BUTTONS - 1}]"


@dataclass(frozen=True)
class SpaceMouseConfig(Section):
    """``sapomdp teleop --input spacemouse`` (pyspacemouse): pushing the cap forward is +x,
    left +y, lifting it +z. Buttons are pyspacemouse's indices; -1 leaves an action unbound."""

    KEY: ClassVar[str] = "teleop.spacemouse"

    deadband: float = setting(
        0.1, doc="Share of full deflection read as rest, per axis.", bounds="[0, 1)"
    )
    max_speed_mps: float = setting(
        0.1, doc="The command at full deflection.", unit="m/s", bounds=_SPEED
    )
    axis_x: SpaceMouseAxis = setting(SpaceMouseAxis.Y, doc="The cap's axis that moves along x.")
    invert_x: bool = setting(False, doc="Negate axis_x.")
    axis_y: SpaceMouseAxis = setting(SpaceMouseAxis.X, doc="The cap's axis that moves along y.")
    invert_y: bool = setting(
        True, doc="Negate axis_y (the cap pushed right is x > 0: the robot's right, −y)."
    )
    axis_z: SpaceMouseAxis = setting(SpaceMouseAxis.Z, doc="The cap's axis that moves along z.")
    invert_z: bool = setting(False, doc="Negate axis_z.")
    button_grasp: int = setting(
        0, doc="The button that grasps (0: the left one; -1: unbound).", bounds=_BUTTON
    )
    button_assistance: int = setting(
        1,
        doc="The button that toggles the robot's assistance (1: the right one; -1: unbound).",
        bounds=_BUTTON,
    )
    button_reset: int = setting(
        -1, doc="The button that starts the episode again (-1: unbound).", bounds=_BUTTON
    )

    def check(self) -> None:
        _require_distinct(self.KEY, _fields(self, "axis_"), "axis")
        _require_distinct(self.KEY, _fields(self, "button_"), "action", unbound=-1)


@dataclass(frozen=True)
class TeleopConfig(Section):
    """A person at the controls (``sapomdp teleop``): key hold time and the devices' mappings."""

    KEY: ClassVar[str] = "teleop"

    hold_steps: int = setting(
        3, doc="Control steps one key press keeps its direction active.", bounds="[1, 100]"
    )
    terminal_keys: TerminalKeys = setting(factory=TerminalKeys, doc="The keys of --input terminal.")
    gamepad: GamepadConfig = setting(factory=GamepadConfig, doc="The mapping of --input gamepad.")
    spacemouse: SpaceMouseConfig = setting(
        factory=SpaceMouseConfig, doc="The mapping of --input spacemouse."
    )
