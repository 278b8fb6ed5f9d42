"""``sapomdp export-bag``: write a recorded episode as a ROS 1 bag and/or a rosbag2 MCAP."""

from __future__ import annotations

import argparse
from pathlib import Path

from sapomdp.autonomy.run_directory import read_summary, summary_says_interrupted
from sapomdp.commands._output_paths import OutputKind, require_writable

NAME = "export-bag"
HELP = (
    "Write RUN_DIR's episode as a ROS 1 .bag and/or rosbag2 MCAP with the ROS node's topics "
    "(for rosbag play, ros2 bag play, Foxglove)."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from sapomdp.ros.bag import BagFormat

    parser.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="a `sapomdp demo` run")
    parser.add_argument(
        "--format",
        choices=[f.value for f in BagFormat],
        default=BagFormat.ROS1.value,
        help="ros1: .bag; mcap: rosbag2 directory with MCAP storage; both",
    )
    parser.add_argument(
        "--out",
        type=Path,
        help="output .bag file (ros1), rosbag2 directory (mcap) or stem (both); "
        "default RUN_DIR/episode.bag, RUN_DIR/episode_rosbag2",
    )
    parser.add_argument(
        "--start-time",
        type=float,
        metavar="UNIX_S",
        help="Unix time of the episode start (default: file time minus the episode duration)",
    )


def run(args: argparse.Namespace) -> int:
    from sapomdp.ros.bag import BagFormat, export_bag, output_paths

    fmt = BagFormat(args.format)
    kinds = {BagFormat.ROS1: OutputKind.FILE, BagFormat.MCAP: OutputKind.DIRECTORY}
    option = "--out" if args.out is not None else "RUN_DIR"
    for bag_format, path in output_paths(args.run_dir, fmt, args.out).items():
        require_writable(option, path, kinds[bag_format])
    paths = export_bag(args.run_dir, fmt, args.out, start_time_s=args.start_time)
    summary = read_summary(args.run_dir)
    stopped = ""
    if summary_says_interrupted(summary):
        stopped = f"  (an interrupted run: its {summary.get('steps')} steps done)"
    for written, path in paths.items():
        print(f"{written.value}: {path}{stopped}")
    return 0
