"""Where a headless session shows itself: the live terminal display on a tty
(:mod:`sapomdp.teleop.live_terminal`), else one line per step with operator input."""

from __future__ import annotations

import sys
from typing import Protocol

from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.teleop.keymap import KeyMap
from sapomdp.teleop.session import TeleopSession


class StatusDisplay(Protocol):
    def update(self, session: TeleopSession, record: StepRecord | None) -> None:
        """Show the session after a control step (``record`` ``None``: the episode is over)."""
        ...

    def close(self) -> None:
        """Leave the terminal as it was."""
        ...


class LineDisplay:
    """The key help once, then a line (time, belief, entropy) for each step with input."""

    def __init__(self, keymap: KeyMap) -> None:
        self.keymap = keymap
        print("sapomdp teleop keys:\n" + keymap.help_text(), flush=True)

    def update(self, session: TeleopSession, record: StepRecord | None) -> None:
        if record is not None and record.operator_input != "none":
            belief = "  ".join(f"{k} {v:.2f}" for k, v in record.belief.items())
            print(
                f"t={record.time_s:5.1f}s  {belief}  H={record.entropy_bits:.2f} bits", flush=True
            )

    def close(self) -> None:
        """Nothing to restore."""


def make_display(keymap: KeyMap) -> StatusDisplay:
    """The live display when stdout is a terminal, else :class:`LineDisplay`."""
    if sys.stdout.isatty():
        from sapomdp.teleop.live_terminal import LiveTerminalDisplay

        return LiveTerminalDisplay(keymap)
    return LineDisplay(keymap)
