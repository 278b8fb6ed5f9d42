"""``sapomdp teleop``: steer the simulated Sawyer yourself, with the POMDP assisting.

Opens the MuJoCo viewer on the robosuite scene (``--input viewer``, needs a display) or reads
keys from the terminal (``--input terminal``). Each session is recorded to ``episode.jsonl``
and ``summary.json`` in ``--out``. Without a display the viewer input exits with status 2.
"""

from __future__ import annotations

import argparse
import datetime as dt
import sys
from enum import StrEnum
from pathlib import Path

from sapomdp.commands._config_args import add_config_arguments, config_from_args
from sapomdp.errors import UserError

NAME = "teleop"
HELP = "drive the simulated Sawyer from the keyboard with shared autonomy (MuJoCo viewer)"


class InputSource(StrEnum):
    VIEWER = "viewer"  #: keys pressed in the MuJoCo viewer window
    TERMINAL = "terminal"  #: keys typed in this terminal (raw tty)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)
    parser.add_argument("--out", type=Path, default=None, help="session directory (runs/<time>)")
    parser.add_argument(
        "--input",
        choices=[s.value for s in InputSource],
        default=InputSource.VIEWER.value,
        help="where key presses come from (default: viewer)",
    )
    parser.add_argument(
        "--max-seconds", type=float, default=None, help="end the session after this long (s)"
    )
    parser.add_argument(
        "--hold-steps",
        type=int,
        default=None,
        help="control steps one key press keeps moving (teleop.hold_steps, default 3 = 0.3 s)",
    )


def run(args: argparse.Namespace) -> int:
    source = InputSource(args.input)
    hold = [] if args.hold_steps is None else [f"teleop.hold_steps={args.hold_steps}"]
    config = config_from_args(args, ["episode.backend=robosuite", *hold])
    out_dir = args.out or Path("runs") / ("teleop-" + dt.datetime.now().strftime("%Y%m%d-%H%M%S"))
    if source is InputSource.VIEWER:
        from sapomdp.teleop.viewer import require_display, run_viewer_teleop

        require_display()  # before loading MuJoCo: fail fast with one line
        summary = run_viewer_teleop(config, out_dir, max_seconds=args.max_seconds)
    else:
        from sapomdp.teleop.terminal import run_terminal_teleop

        summary = run_terminal_teleop(config, out_dir)
    print(f"session recorded to {out_dir} ({summary['steps']} steps)")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run this command alone (``python -m sapomdp.commands.teleop``), as ``sapomdp teleop``."""
    parser = argparse.ArgumentParser(prog="sapomdp teleop", description=HELP)
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run(args)
    except UserError as exc:
        print(f"sapomdp teleop: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
