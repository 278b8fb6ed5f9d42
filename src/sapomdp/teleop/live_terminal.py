"""The live terminal display of a headless session (``sapomdp teleop --input terminal``,
``gamepad``, ``spacemouse``): rich's live rendering of a :class:`~sapomdp.teleop.status.
SessionStatus`, redrawn every control step in place — belief bars per object, entropy in bits,
mode, episode and step, end-effector position, last input, what happened, and the help."""

from __future__ import annotations

from rich.console import Console, Group, RenderableType
from rich.live import Live
from rich.table import Table
from rich.text import Text

from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.teleop.keymap import KeyMap
from sapomdp.teleop.session import TeleopSession
from sapomdp.teleop.status import SessionStatus, session_status, text_bar

#: Width of a belief bar, characters.
BAR_WIDTH = 30


def render_status(status: SessionStatus, keymap: KeyMap, show_help: bool) -> Group:
    """The display for one snapshot."""
    beliefs = Table.grid(padding=(0, 2))
    for name, p in status.belief.items():
        beliefs.add_row(name, f"{p:4.2f}", text_bar(p, BAR_WIDTH, "█", "·"))
    x, y, z = status.ee_position
    lines: list[RenderableType] = [
        Text(f"sapomdp teleop - episode {status.episode}, step {status.steps}", style="bold"),
        beliefs,
        Text(f"entropy   {status.entropy_bits:.2f} bits"),
        Text(f"mode      {status.mode}"),
        Text(f"position  x {x:+.3f}  y {y:+.3f}  z {z:+.3f} m"),
        Text(f"last input  {status.last_input}"),
        Text(status.event, style="bold"),
    ]
    lines += [Text(line) for line in keymap.help_lines()] if show_help else [Text(status.help_hint)]
    return Group(*lines)


class LiveTerminalDisplay:
    """Prints the key help once, then redraws :func:`render_status` in place after every
    control step."""

    def __init__(self, keymap: KeyMap, console: Console | None = None) -> None:
        self.keymap = keymap
        shown = Console() if console is None else console
        shown.print("sapomdp teleop keys:\n" + keymap.help_text(), markup=False, highlight=False)
        self._live = Live(
            Text("sapomdp teleop: starting"),
            console=shown,
            auto_refresh=False,
            transient=False,
        )
        self._live.start()

    def update(self, session: TeleopSession, record: StepRecord | None) -> None:
        status = session_status(session, self.keymap)
        self._live.update(render_status(status, self.keymap, session.show_help), refresh=True)

    def close(self) -> None:
        self._live.stop()
