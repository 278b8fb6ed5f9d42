"""``sapomdp teleop``: steer the arm yourself, with the POMDP assisting.

``--input viewer`` opens the MuJoCo viewer on the robosuite scene (needs a display);
``terminal``, ``gamepad`` and ``spacemouse`` run headless with a live display in the terminal;
``replay FILE`` re-runs a recorded session from its ``inputs.jsonl`` (with the recorded
``config.json`` beside it). Each session is recorded to ``episode.jsonl``, ``inputs.jsonl`` and
``summary.json`` in ``--out``. A missing display, device or library exits with status 2.
"""

from __future__ import annotations

import argparse
import datetime as dt
import math
import sys
from pathlib import Path

from sapomdp.commands._config_args import (
    PERSON_FACING_DEFAULTS,
    add_config_arguments,
    config_from_args,
)
from sapomdp.commands._output_paths import OutputKind, require_writable
from sapomdp.commands.view import add_live_arguments, keep_serving, open_live
from sapomdp.config import ArmKind, read_run_config
from sapomdp.errors import UserError
from sapomdp.teleop.devices import InputSource

NAME = "teleop"
HELP = "drive the arm with keys, a gamepad or a SpaceMouse, with shared autonomy"

_SOURCE_HELP = {
    InputSource.VIEWER: "keypad keys in the MuJoCo viewer window",
    InputSource.TERMINAL: "keys typed in this terminal",
    InputSource.GAMEPAD: "an SDL2 game controller (pygame)",
    InputSource.SPACEMOUSE: "a 3Dconnexion SpaceMouse (pyspacemouse)",
    InputSource.REPLAY: "a recorded session's inputs.jsonl (FILE)",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)
    parser.add_argument("--out", type=Path, default=None, help="session directory (runs/<time>)")
    parser.add_argument(
        "--input",
        choices=[s.value for s in InputSource],
        default=InputSource.VIEWER.value,
        help="; ".join(f"{s.value}: {h}" for s, h in _SOURCE_HELP.items()) + " (default: viewer)",
    )
    parser.add_argument(
        "trace", nargs="?", type=Path, default=None, metavar="FILE", help="with --input replay"
    )
    parser.add_argument(
        "--view",
        action="store_true",
        help="with --input gamepad or spacemouse: drive in the MuJoCo viewer window",
    )
    parser.add_argument(
        "--backend",
        choices=[k.value for k in ArmKind],
        default=None,
        help="arm: robosuite Sawyer (default) or kinematic point arm (not with the viewer)",
    )
    parser.add_argument(
        "--max-seconds",
        type=float,
        default=None,
        help="end the session after this long (s, > 0; default: until you quit)",
    )
    add_live_arguments(parser)
    parser.add_argument(
        "--hold-steps",
        type=int,
        default=None,
        help="control steps one key press keeps moving (teleop.hold_steps, default 3 = 0.3 s)",
    )


def _session_dir(args: argparse.Namespace, source: InputSource) -> Path:
    stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    return args.out or Path("runs") / f"teleop-{source.value}-{stamp}"


def run(args: argparse.Namespace) -> int:
    source = InputSource(args.input)
    if args.max_seconds is not None and not (
        math.isfinite(args.max_seconds) and args.max_seconds > 0
    ):
        raise UserError(
            f"--max-seconds must be a positive number of seconds, got {args.max_seconds}"
        )
    if (args.trace is not None) != (source is InputSource.REPLAY):
        raise UserError("a FILE goes with --input replay, and --input replay needs one")
    out_dir = _session_dir(args, source)
    require_writable("--out", out_dir, OutputKind.DIRECTORY)
    if source is InputSource.REPLAY:
        from sapomdp.teleop.input_trace import read_trace
        from sapomdp.teleop.runner import run_replay

        lines = read_trace(args.trace)
        config = read_run_config(
            args.trace.parent, needed_for="a replay needs the recorded session's config"
        )
        live = open_live(args, config, f"teleop {out_dir.name}", NAME)
        observers = [] if live is None else [live]
        summary = run_replay(config, out_dir, lines, observers)
        print(f"replayed {args.trace} into {out_dir} ({summary['steps']} steps)", flush=True)
        if live is not None:
            keep_serving(args, NAME)
        return 0
    hold = [] if args.hold_steps is None else [f"teleop.hold_steps={args.hold_steps}"]
    backend = args.backend or ArmKind.ROBOSUITE.value
    config = config_from_args(
        args, [f"episode.backend={backend}", *hold], defaults=PERSON_FACING_DEFAULTS
    )
    analog = source in (InputSource.GAMEPAD, InputSource.SPACEMOUSE)
    if args.view and not analog:
        raise UserError("--view goes with --input gamepad or spacemouse")
    live = open_live(args, config, f"teleop {out_dir.name}", NAME)
    observers = [] if live is None else [live]
    if source is InputSource.VIEWER or args.view:
        if config.episode.backend is not ArmKind.ROBOSUITE:
            raise UserError("the viewer shows the robosuite Sawyer: use --backend robosuite")
        from sapomdp.teleop.viewer import require_display, run_viewer_teleop

        require_display()  # before loading MuJoCo: fail fast with one line
        device, device_keymap = None, None
        if args.view:
            from sapomdp.teleop.runner import open_device

            device, device_keymap = open_device(source, config)
        summary = run_viewer_teleop(
            config,
            out_dir,
            max_seconds=args.max_seconds,
            device=device,
            device_keymap=device_keymap,
            observers=observers,
        )
    else:
        from sapomdp.teleop.runner import open_device, run_device_teleop

        device, keymap = open_device(source, config)
        summary = run_device_teleop(
            config, out_dir, device, keymap, args.max_seconds, observers=observers
        )
    print(f"session recorded to {out_dir} ({summary['steps']} steps)", flush=True)
    if live is not None:
        keep_serving(args, NAME)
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
