"""A 3Dconnexion SpaceMouse through pyspacemouse.

``pyspacemouse.read()`` returns the device state as a ``SpaceNavigator`` tuple
``(t, x, y, z, roll, pitch, yaw, buttons)``: translations −1…1 (x right, y forward, z up),
rotations, and a list of button states (1 = held). :class:`SpaceMouse` turns each state into an
:class:`~sapomdp.teleop.devices.InputFrame`: the translation through ``[teleop.spacemouse]``'s
axis map, signs and per-axis deadband times ``max_speed_mps``, and a press for every button that
went down since the previous state. The rotations are not used.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

from sapomdp.config import SpaceMouseAxis, SpaceMouseConfig
from sapomdp.errors import UserError
from sapomdp.teleop.devices import InputFrame, Velocity, apply_deadband
from sapomdp.teleop.keymap import Action, KeyBinding, KeyMap


class SpaceMouseState(NamedTuple):
    """pyspacemouse's ``SpaceNavigator`` tuple: time (s), translations and rotations (−1…1),
    button states."""

    t: float
    x: float
    y: float
    z: float
    roll: float
    pitch: float
    yaw: float
    buttons: Sequence[int]


def spacemouse_velocity(state: SpaceMouseState, config: SpaceMouseConfig) -> Velocity:
    """The command (m/s, workspace frame) for one state."""

    def axis(name: SpaceMouseAxis, invert: bool) -> float:
        value = float(getattr(state, name.value))
        return apply_deadband(-value if invert else value, config.deadband)

    v = config.max_speed_mps
    return (
        v * axis(config.axis_x, config.invert_x),
        v * axis(config.axis_y, config.invert_y),
        v * axis(config.axis_z, config.invert_z),
    )


def button_actions(config: SpaceMouseConfig) -> dict[int, Action]:
    """Button index → action (unbound ones, -1, left out)."""
    bound = {
        config.button_grasp: Action.GRASP,
        config.button_assistance: Action.TOGGLE_ASSISTANCE,
        config.button_reset: Action.RESET,
    }
    return {button: action for button, action in bound.items() if button >= 0}


def _open_device() -> Any:
    """The first SpaceMouse pyspacemouse finds (its ``read`` and ``close``)."""
    try:
        import pyspacemouse
    except ImportError:
        raise UserError(
            "--input spacemouse needs pyspacemouse: pip install 'sapomdp[devices]'"
        ) from None
    no_device = (
        "no SpaceMouse found: connect one (and give your user read access to its hidraw "
        "device), or use --input terminal or viewer"
    )
    try:
        device = pyspacemouse.open()
    except Exception as exc:  # pyspacemouse raises a bare Exception for no hidapi / no device
        if "HID API" in str(exc):
            raise UserError(
                "no SpaceMouse: the HID API library is missing (Debian/Ubuntu: "
                "apt install libhidapi-hidraw0)"
            ) from None
        raise UserError(f"{no_device} (pyspacemouse: {exc})") from None
    if device is None:
        raise UserError(no_device)
    return device


class SpaceMouse:
    """A SpaceMouse as an :class:`~sapomdp.teleop.devices.InputDevice`.

    Args:
        config: ``[teleop.spacemouse]``.
        read: returns the device's current state (default: the first SpaceMouse pyspacemouse
            opens). Tests pass recorded states.

    Raises:
        UserError: pyspacemouse is missing or finds no device.
    """

    def __init__(self, config: SpaceMouseConfig, read: Callable[[], Any] | None = None) -> None:
        self.config = config
        self._device: Any = None
        if read is None:
            self._device = _open_device()
            read = self._device.read
        self._read: Callable[[], Any] = read
        self._actions = button_actions(config)
        self._held: tuple[int, ...] = ()

    def poll(self) -> InputFrame:
        raw = self._read()
        state = SpaceMouseState(*raw)
        held = tuple(int(b) for b in state.buttons)
        was = self._held + (0,) * max(0, len(held) - len(self._held))
        self._held = held
        pressed = tuple(
            self._actions[i]
            for i, now in enumerate(held)
            if now and not was[i] and i in self._actions
        )
        return InputFrame(pressed, spacemouse_velocity(state, self.config))

    def close(self) -> None:
        if self._device is not None:
            self._device.close()


_CAP_MOTIONS = {
    SpaceMouseAxis.X: ("right", "left"),
    SpaceMouseAxis.Y: ("forward", "back"),
    SpaceMouseAxis.Z: ("up", "down"),
}
_BUTTON_NAMES = {0: "left button", 1: "right button"}


def spacemouse_keymap(config: SpaceMouseConfig) -> KeyMap:
    """The SpaceMouse's controls as a :class:`~sapomdp.teleop.keymap.KeyMap` (labels only)."""

    def cap(axis: SpaceMouseAxis, invert: bool, positive: bool) -> str:
        plus, minus = _CAP_MOTIONS[axis]
        return f"cap {plus if positive != invert else minus}"

    moves = [
        (Action.MOVE_POS_X, cap(config.axis_x, config.invert_x, True)),
        (Action.MOVE_NEG_X, cap(config.axis_x, config.invert_x, False)),
        (Action.MOVE_POS_Y, cap(config.axis_y, config.invert_y, True)),
        (Action.MOVE_NEG_Y, cap(config.axis_y, config.invert_y, False)),
        (Action.MOVE_POS_Z, cap(config.axis_z, config.invert_z, True)),
        (Action.MOVE_NEG_Z, cap(config.axis_z, config.invert_z, False)),
    ]
    buttons = [(a, _BUTTON_NAMES.get(b, f"button {b}")) for b, a in button_actions(config).items()]
    return KeyMap(tuple(KeyBinding(label, label, action) for action, label in moves + buttons))
