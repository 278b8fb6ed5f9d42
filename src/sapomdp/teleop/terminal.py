"""A second input path: read single key presses from the terminal (raw tty, no echo).

``sapomdp teleop --input terminal`` runs the same session headless (no viewer window) with
:func:`~sapomdp.teleop.keymap.terminal_keymap` of ``config.teleop.terminal_keys``, printing the
belief after each step that changed it noticeably. Unix only (``termios``).
"""

from __future__ import annotations

import os
import select
import sys
import time
from pathlib import Path
from typing import Any

from sapomdp.autonomy.config import SAConfig
from sapomdp.errors import UserError
from sapomdp.teleop.keymap import terminal_keymap
from sapomdp.teleop.session import TeleopSession


class RawTerminal:
    """Context manager: puts stdin in cbreak mode (keys arrive unbuffered, not echoed) and
    restores the previous mode on exit."""

    def __init__(self) -> None:
        if not sys.stdin.isatty():
            raise UserError("--input terminal needs an interactive terminal (stdin is not a tty)")
        self._fd = sys.stdin.fileno()
        self._saved: Any = None

    def __enter__(self) -> RawTerminal:
        import termios
        import tty

        self._saved = termios.tcgetattr(self._fd)
        tty.setcbreak(self._fd)
        return self

    def __exit__(self, *exc: object) -> None:
        import termios

        if self._saved is not None:
            termios.tcsetattr(self._fd, termios.TCSADRAIN, self._saved)

    def read_keys(self, timeout_s: float) -> list[str]:
        """Characters typed within ``timeout_s`` seconds (possibly none)."""
        keys: list[str] = []
        deadline = time.monotonic() + timeout_s
        while True:
            remaining = max(0.0, deadline - time.monotonic())
            ready, _, _ = select.select([self._fd], [], [], remaining)
            if not ready:
                return keys
            keys.append(os.read(self._fd, 1).decode(errors="replace"))


def run_terminal_teleop(config: SAConfig, out_dir: Path) -> dict[str, object]:
    """Run a session driven from the terminal (keys: ``config.teleop.terminal_keys``) until
    the quit key; returns the summary."""
    keymap = terminal_keymap(config.teleop.terminal_keys)
    from sapomdp.robot.sawyer import RobosuiteSawyerArm

    arm = RobosuiteSawyerArm.from_config(config)
    session = TeleopSession(config, arm, out_dir)
    print("sapomdp teleop keys:\n" + keymap.help_text(), flush=True)
    try:
        with RawTerminal() as term:
            while not session.quit_requested:
                for key in term.read_keys(config.model.dt):
                    action = keymap.action_for(key)
                    if action is not None:
                        session.handle(action)
                        if session.show_help:
                            print(keymap.help_text(), flush=True)
                record = session.step()
                if record is not None and record.operator_input != "none":
                    belief = "  ".join(f"{k} {v:.2f}" for k, v in record.belief.items())
                    print(f"t={record.time_s:5.1f}s  {belief}  H={record.entropy_bits:.2f} bits")
    finally:
        summary = session.close()
        arm.close()
    return summary
