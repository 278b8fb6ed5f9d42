"""A gamepad through pygame's SDL2 game-controller API (``pygame._sdl2.controller``).

SDL maps every known pad (Xbox, PlayStation, Switch Pro, most generic USB pads; more with
``SDL_GAMECONTROLLERCONFIG``) onto one layout: two sticks (−1…1), two triggers (0…1) and named
buttons. ``[teleop.gamepad]`` says which axis drives x, y and z and which button does what
(:class:`~sapomdp.config.GamepadConfig`); the command is
``max_speed_mps · (x, y, z)`` with the stick's radial deadband and the triggers' own.

No window is opened: SDL runs with the dummy video driver unless ``SDL_VIDEODRIVER`` is set,
and joystick events are delivered without window focus.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

from sapomdp.config import ControllerAxis, ControllerButton, GamepadConfig
from sapomdp.errors import UserError
from sapomdp.teleop.devices import InputFrame, Velocity, apply_deadband
from sapomdp.teleop.keymap import Action, KeyBinding, KeyMap

#: Raw SDL axis values are int16; this is full deflection.
AXIS_FULL_SCALE = 32767.0

#: SDL_GameControllerAxis and SDL_GameControllerButton numbers (SDL_gamecontroller.h).
SDL_AXES: dict[ControllerAxis, int] = {axis: i for i, axis in enumerate(ControllerAxis)}
SDL_BUTTONS: dict[ControllerButton, int] = {b: i for i, b in enumerate(ControllerButton)}

_TRIGGERS = (ControllerAxis.LEFTTRIGGER, ControllerAxis.RIGHTTRIGGER)


def button_actions(config: GamepadConfig) -> dict[ControllerButton, Action]:
    """Which button does what."""
    return {
        config.button_grasp: Action.GRASP,
        config.button_assistance: Action.TOGGLE_ASSISTANCE,
        config.button_reset: Action.RESET,
        config.button_help: Action.HELP,
        config.button_quit: Action.QUIT,
    }


def gamepad_velocity(axes: Mapping[ControllerAxis, float], config: GamepadConfig) -> Velocity:
    """The command (m/s, workspace frame) for axis positions (sticks −1…1, triggers 0…1).

    The (x, y) stick deflection gets a radial deadband (a diagonal push keeps its direction)
    and is capped at 1; z is the plus trigger minus the minus trigger, each with the deadband.
    """
    x = axes.get(config.axis_x, 0.0) * (-1.0 if config.invert_x else 1.0)
    y = axes.get(config.axis_y, 0.0) * (-1.0 if config.invert_y else 1.0)
    radius = math.hypot(x, y)
    scale = 0.0 if radius == 0.0 else apply_deadband(min(radius, 1.0), config.deadband) / radius
    z = apply_deadband(axes.get(config.axis_plus_z, 0.0), config.deadband) - apply_deadband(
        axes.get(config.axis_minus_z, 0.0), config.deadband
    )
    v = config.max_speed_mps
    return (v * scale * x, v * scale * y, v * z)


def _load_pygame() -> Any:
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS", "1")
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame
        from pygame._sdl2 import controller
    except ImportError:
        raise UserError("--input gamepad needs pygame: pip install 'sapomdp[devices]'") from None
    pygame.display.init()
    pygame.joystick.init()
    controller.init()
    return pygame, controller


class Gamepad:
    """The first SDL game controller (``index``) as an :class:`~sapomdp.teleop.devices.
    InputDevice`: axes read at each poll, button presses from SDL's event queue (none lost
    between polls).

    Raises:
        UserError: pygame is not installed, no controller is connected, or the joystick has
            no game-controller mapping.
    """

    def __init__(self, config: GamepadConfig, index: int = 0) -> None:
        self.config = config
        self._pygame, controller = _load_pygame()
        self._pygame.event.pump()
        count = self._pygame.joystick.get_count()
        if count <= index:
            raise UserError(
                f"no gamepad found: SDL sees {count} joystick(s); connect one, "
                "or use --input terminal or viewer"
            )
        if not controller.is_controller(index):
            name = self._pygame.joystick.Joystick(index).get_name()
            raise UserError(
                f"joystick {index} ({name!r}) has no SDL game-controller mapping; "
                "add one with SDL_GAMECONTROLLERCONFIG"
            )
        self._pad = controller.Controller(index)
        self.name = str(self._pad.name)
        self._actions = button_actions(config)
        self._button_down = self._pygame.CONTROLLERBUTTONDOWN

    def axes(self) -> dict[ControllerAxis, float]:
        """Every axis now, scaled to −1…1 (sticks) and 0…1 (triggers)."""
        out = {}
        for axis, sdl in SDL_AXES.items():
            value = max(-1.0, min(1.0, self._pad.get_axis(sdl) / AXIS_FULL_SCALE))
            out[axis] = max(0.0, value) if axis in _TRIGGERS else value
        return out

    def poll(self) -> InputFrame:
        by_number = {SDL_BUTTONS[b]: a for b, a in self._actions.items()}
        actions = tuple(
            by_number[event.button]
            for event in self._pygame.event.get()
            if event.type == self._button_down and event.button in by_number
        )
        return InputFrame(actions, gamepad_velocity(self.axes(), self.config))

    def close(self) -> None:
        self._pad.quit()


_STICK_NAMES = {
    ControllerAxis.LEFTX: ("left stick", "right", "left"),
    ControllerAxis.LEFTY: ("left stick", "down", "up"),
    ControllerAxis.RIGHTX: ("right stick", "right", "left"),
    ControllerAxis.RIGHTY: ("right stick", "down", "up"),
}


def _axis_label(axis: ControllerAxis, positive: bool) -> str:
    """How a person names pushing ``axis`` toward its positive (or negative) end."""
    if axis in _TRIGGERS:
        return f"{'left' if axis is ControllerAxis.LEFTTRIGGER else 'right'} trigger"
    stick, plus, minus = _STICK_NAMES[axis]
    return f"{stick} {plus if positive else minus}"


def gamepad_keymap(config: GamepadConfig) -> KeyMap:
    """The gamepad's controls as a :class:`~sapomdp.teleop.keymap.KeyMap` (labels only: for
    the status, the help and the README table)."""
    moves = [
        (Action.MOVE_POS_X, _axis_label(config.axis_x, not config.invert_x)),
        (Action.MOVE_NEG_X, _axis_label(config.axis_x, config.invert_x)),
        (Action.MOVE_POS_Y, _axis_label(config.axis_y, not config.invert_y)),
        (Action.MOVE_NEG_Y, _axis_label(config.axis_y, config.invert_y)),
        (Action.MOVE_POS_Z, _axis_label(config.axis_plus_z, True)),
        (Action.MOVE_NEG_Z, _axis_label(config.axis_minus_z, True)),
    ]
    buttons = [(a, f"{b.value.upper()} button") for b, a in button_actions(config).items()]
    return KeyMap(tuple(KeyBinding(label, label, action) for action, label in moves + buttons))
