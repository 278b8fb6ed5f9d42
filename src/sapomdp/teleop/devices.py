"""One protocol for every way a person drives a teleop session.

An :class:`InputDevice` is polled once per control step and returns an :class:`InputFrame`:
the :class:`~sapomdp.teleop.keymap.Action` s of the buttons or keys pressed since the last
poll, and — for an analog device (gamepad, SpaceMouse) — the continuous velocity command it
holds now, in m/s in the workspace frame (+x away from the robot, +y the robot's left, +z up).
Key devices (the viewer's keypad, the terminal) report moves as actions; the session turns
them into held key presses, the discrete input of today's belief. Analog devices report a
velocity; the session passes it to :meth:`~sapomdp.autonomy.loop.SharedControlLoop.
step_velocity` (the continuous likelihood).

The devices: :class:`KeyQueue` (the MuJoCo viewer's key callback), :class:`TerminalKeyboard`
(raw tty), :class:`~sapomdp.teleop.gamepad.Gamepad` (pygame, SDL2 game controllers),
:class:`~sapomdp.teleop.spacemouse.SpaceMouse` (pyspacemouse) and
:func:`~sapomdp.teleop.input_trace.replay_trace` (a recorded session's ``inputs.jsonl``).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Protocol

from sapomdp.teleop.keymap import Action, KeyMap
from sapomdp.teleop.terminal import RawTerminal

#: A velocity command, m/s, workspace frame (x, y, z).
Velocity = tuple[float, float, float]


class InputSource(StrEnum):
    """``sapomdp teleop --input``."""

    VIEWER = "viewer"  #: keys pressed in the MuJoCo viewer window (numeric keypad)
    TERMINAL = "terminal"  #: keys typed in this terminal (raw tty)
    GAMEPAD = "gamepad"  #: an SDL2 game controller through pygame
    SPACEMOUSE = "spacemouse"  #: a 3Dconnexion SpaceMouse through pyspacemouse
    REPLAY = "replay"  #: a recorded session's inputs.jsonl, step by step


@dataclass(frozen=True)
class InputFrame:
    """What a device reported at one poll: ``actions`` in the order pressed, and the analog
    command it holds (m/s, workspace frame), ``None`` for a key device."""

    actions: tuple[Action, ...] = ()
    velocity_mps: Velocity | None = None


class InputDevice(Protocol):
    """A source of operator input, polled once per control step."""

    def poll(self) -> InputFrame:
        """The presses since the last poll and the current analog command (never blocks)."""
        ...

    def close(self) -> None:
        """Release the device."""
        ...


def apply_deadband(value: float, deadband: float) -> float:
    """``value`` ∈ [−1, 1] with ``|value| ≤ deadband`` read as 0 and the rest rescaled to reach
    ±1 at full deflection (no jump at the deadband's edge)."""
    magnitude = min(abs(value), 1.0)
    if magnitude <= deadband:
        return 0.0
    scaled = (magnitude - deadband) / (1.0 - deadband)
    return scaled if value > 0 else -scaled


@dataclass
class KeyQueue:
    """Key codes handed over from another thread (the viewer's key callback), as a device."""

    keymap: KeyMap
    _lock: threading.Lock = field(default_factory=threading.Lock)
    _pending: list[Action] = field(default_factory=list)

    def push_code(self, code: int | str) -> None:
        """A key went down (called from the input thread); unbound keys are ignored."""
        action = self.keymap.action_for(code)
        if action is not None:
            with self._lock:
                self._pending.append(action)

    def poll(self) -> InputFrame:
        with self._lock:
            out, self._pending = self._pending, []
        return InputFrame(tuple(out))

    def close(self) -> None:
        """Nothing to release: the viewer owns the window."""


class TerminalKeyboard:
    """Keys typed in this terminal (cbreak mode, no echo) through ``keymap``; Unix only.

    Raises:
        UserError: stdin is not a terminal.
    """

    def __init__(self, keymap: KeyMap) -> None:
        self.keymap = keymap
        self._terminal = RawTerminal()
        self._terminal.__enter__()

    def poll(self) -> InputFrame:
        keys = self._terminal.read_keys(0.0)
        actions = (self.keymap.action_for(k) for k in keys)
        return InputFrame(tuple(a for a in actions if a is not None))

    def close(self) -> None:
        self._terminal.__exit__(None, None, None)
