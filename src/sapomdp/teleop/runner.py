"""Sessions driven by an :class:`~sapomdp.teleop.devices.InputDevice` without the viewer
window: the terminal keyboard, a gamepad, a SpaceMouse (in real time, one control step per
Δt), and the replay of a recorded ``inputs.jsonl`` (as fast as the arm steps)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sapomdp.assembly import make_arm
from sapomdp.autonomy.episode import StepObserver
from sapomdp.config import SAConfig
from sapomdp.teleop.devices import InputDevice, InputSource, TerminalKeyboard
from sapomdp.teleop.input_trace import TraceLine, replay_trace
from sapomdp.teleop.keymap import KeyMap, terminal_keymap
from sapomdp.teleop.session import TeleopSession
from sapomdp.teleop.status_display import StatusDisplay, make_display


def run_device_teleop(
    config: SAConfig,
    out_dir: Path,
    device: InputDevice,
    keymap: KeyMap,
    max_seconds: float | None = None,
    display: StatusDisplay | None = None,
    observers: Sequence[StepObserver] = (),
) -> dict[str, Any]:
    """Poll ``device`` and step the session once per ``model.dt`` (wall clock) until the quit
    action or ``max_seconds``; show the session on ``display`` (default: the live terminal
    display on a tty, else a line per step with input). Returns the summary."""
    try:
        arm = make_arm(config)
        try:
            return _run_in_real_time(
                TeleopSession(config, arm, out_dir, observers),
                device,
                keymap,
                max_seconds,
                display,
            )
        finally:
            arm.close()
    finally:
        device.close()


def _run_in_real_time(
    session: TeleopSession,
    device: InputDevice,
    keymap: KeyMap,
    max_seconds: float | None,
    display: StatusDisplay | None,
) -> dict[str, Any]:
    shown = make_display(keymap) if display is None else display
    dt = session.config.model.dt
    start = next_tick = time.monotonic()
    try:
        while not session.quit_requested:
            if max_seconds is not None and time.monotonic() - start > max_seconds:
                break
            session.apply(device.poll())
            if session.quit_requested:
                break
            record = session.step()
            shown.update(session, record)
            next_tick += dt
            delay = next_tick - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            else:  # behind (slow machine): keep the period, drop the backlog
                next_tick = time.monotonic()
    finally:
        summary = session.close()
        shown.close()
    return summary


def run_replay(
    config: SAConfig,
    out_dir: Path,
    lines: list[TraceLine],
    observers: Sequence[StepObserver] = (),
) -> dict[str, Any]:
    """Re-run a recorded session from its input trace (``observers`` receive every step);
    returns the summary."""
    arm = make_arm(config)
    session = TeleopSession(config, arm, out_dir, observers)
    try:
        replay_trace(session, lines)
    finally:
        summary = session.close()
        arm.close()
    return summary


def open_device(source: InputSource, config: SAConfig) -> tuple[InputDevice, KeyMap]:
    """The device ``source`` names (not the viewer or a replay) and the key map its controls
    are named by.

    Raises:
        UserError: no such device here, or its library is missing (one line).
    """
    if source is InputSource.TERMINAL:
        keymap = terminal_keymap(config.teleop.terminal_keys)
        return TerminalKeyboard(keymap), keymap
    if source is InputSource.GAMEPAD:
        from sapomdp.teleop.gamepad import Gamepad, gamepad_keymap

        return Gamepad(config.teleop.gamepad), gamepad_keymap(config.teleop.gamepad)
    if source is InputSource.SPACEMOUSE:
        from sapomdp.teleop.spacemouse import SpaceMouse, spacemouse_keymap

        return SpaceMouse(config.teleop.spacemouse), spacemouse_keymap(config.teleop.spacemouse)
    raise ValueError(f"{source.value} is not a device opened here")
