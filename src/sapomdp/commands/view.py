"""``sapomdp view``: open a run, a teleop session or a study in the run explorer (Rerun's web
viewer, served from this machine), or save it as a ``.rrd`` recording.

See docs/explorer.md. The viewer is the optional ``view`` extra (rerun-sdk)."""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sapomdp.commands._output_paths import OutputKind, require_writable
from sapomdp.errors import UserError

if TYPE_CHECKING:
    from sapomdp.config import SAConfig

NAME = "view"
HELP = "Open a run (or a study, episode by episode) in the timeline explorer, or --save it."

#: Said when the viewer's package is missing.
MISSING_VIEWER = "the run explorer needs rerun-sdk: pip install 'sapomdp[view]'"


def require_viewer() -> None:
    """Raises :class:`UserError` (one line naming the extra) when rerun-sdk is missing."""
    try:
        importlib.import_module("rerun")
    except ModuleNotFoundError:
        raise UserError(MISSING_VIEWER) from None


def add_live_arguments(parser: argparse.ArgumentParser) -> None:
    """``--live``, ``--live-port`` and ``--live-seconds``, shared by demo, teleop and ros."""
    parser.add_argument(
        "--live",
        action="store_true",
        help="stream every step to the run explorer (web viewer; needs sapomdp[view])",
    )
    parser.add_argument(
        "--live-port", type=int, default=9090, help="web viewer port for --live (0: any free)"
    )
    parser.add_argument(
        "--live-seconds",
        type=float,
        default=None,
        metavar="S",
        help="with --live: keep serving S seconds after the run ends (default: until Ctrl-C)",
    )


def check_live_arguments(args: argparse.Namespace) -> None:
    """Raises :class:`UserError` for bad ``--live-*`` options, or ``--live`` without the
    viewer installed."""
    if not args.live:
        if args.live_seconds is not None:
            raise UserError("--live-seconds goes with --live")
        return
    if not 0 <= args.live_port <= 65535:
        raise UserError(f"--live-port {args.live_port} must be in 0..65535")
    if args.live_seconds is not None and not args.live_seconds > 0:
        raise UserError(f"--live-seconds {args.live_seconds} must be > 0")
    require_viewer()


def open_live(args: argparse.Namespace, config: SAConfig, label: str, command: str) -> Any:
    """The live explorer ``--live`` asks for (``None`` without it), its address printed.

    Raises:
        UserError: as :func:`check_live_arguments`; the port is taken.
    """
    check_live_arguments(args)
    if not args.live:
        return None
    from sapomdp.explorer.live import LiveExplorer

    live = LiveExplorer(config, label, args.live_port)
    print(f"sapomdp {command}: run explorer at {live.served.web_url}", file=sys.stderr, flush=True)
    return live


def keep_serving(args: argparse.Namespace, command: str) -> None:
    """After a ``--live`` run: serve until ``--live-seconds`` pass or Ctrl-C."""
    from sapomdp.explorer.viewer import wait

    until = "" if args.live_seconds is not None else " (Ctrl-C to stop)"
    print(f"sapomdp {command}: the run explorer keeps serving{until}", file=sys.stderr, flush=True)
    try:
        wait(args.live_seconds)
    except KeyboardInterrupt:
        print(file=sys.stderr)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "path",
        type=Path,
        metavar="PATH",
        help="a run directory, a directory of runs (a study), or saved .rrd recording(s)",
    )
    parser.add_argument(
        "--save",
        type=Path,
        default=None,
        metavar="FILE",
        help="write the recording (.rrd; a directory for several episodes) and exit",
    )
    parser.add_argument(
        "--episode",
        type=int,
        default=None,
        metavar="N",
        help="only the N-th episode (1-based, as --list numbers them)",
    )
    parser.add_argument("--list", action="store_true", help="list the episodes found and exit")
    parser.add_argument(
        "--port", type=int, default=9090, help="web viewer port (default 9090; 0: any free)"
    )
    parser.add_argument(
        "--serve-seconds",
        type=float,
        default=None,
        metavar="S",
        help="stop serving after S seconds (default: until Ctrl-C)",
    )


def _is_recording(path: Path) -> bool:
    if path.is_file():
        return path.suffix == ".rrd"
    return path.is_dir() and any(path.glob("*.rrd")) and not any(path.rglob("episode.jsonl"))


def run(args: argparse.Namespace) -> int:
    if not 0 <= args.port <= 65535:
        raise UserError(f"--port {args.port} must be in 0..65535")
    if args.serve_seconds is not None and not args.serve_seconds > 0:
        raise UserError(f"--serve-seconds {args.serve_seconds} must be > 0")
    if args.save is not None:
        require_writable("--save", args.save, OutputKind.FILE)
    require_viewer()
    from sapomdp.explorer import viewer
    from sapomdp.explorer.episodes import find_episodes

    if _is_recording(args.path):
        if args.save is not None or args.episode is not None or args.list:
            raise UserError("a saved recording only reopens: --save, --episode, --list need runs")
        files = viewer.recording_files(args.path)
        served = viewer.serve_saved(files, args.port)
        print(f"sapomdp view: {len(files)} recording(s) at {served.web_url}", flush=True)
        viewer.wait(args.serve_seconds)
        return 0
    episodes = find_episodes(args.path)
    if args.list:
        for i, episode in enumerate(episodes, start=1):
            print(f"{i:4d}  {episode.label}  ({len(episode.records)} steps)")
        return 0
    if args.episode is not None:
        if not 1 <= args.episode <= len(episodes):
            raise UserError(
                f"--episode {args.episode} is not one of 1..{len(episodes)} (see --list)"
            )
        episodes = [episodes[args.episode - 1]]
    if args.save is not None:
        files = viewer.save_episodes(episodes, args.save)
        print(f"wrote {', '.join(str(f) for f in files)}")
        return 0
    served = viewer.serve_episodes(episodes, args.port)
    print(
        f"sapomdp view: {len(episodes)} episode(s) at {served.web_url} (Ctrl-C to stop)",
        flush=True,
    )
    print(f"sapomdp view: recordings at {served.source_url}", file=sys.stderr, flush=True)
    viewer.wait(args.serve_seconds)
    return 0
