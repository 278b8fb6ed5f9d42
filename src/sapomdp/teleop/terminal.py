"""Single key presses from the terminal (raw tty, no echo), for ``sapomdp teleop --input
terminal`` (:class:`~sapomdp.teleop.devices.TerminalKeyboard`). Unix only (``termios``)."""

from __future__ import annotations

import os
import select
import sys
import time
from typing import Any

from sapomdp.errors import UserError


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
