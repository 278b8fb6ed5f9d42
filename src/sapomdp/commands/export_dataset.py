"""``sapomdp export-dataset``: write recorded runs as a Minari, LeRobot or robomimic dataset."""

from __future__ import annotations

import argparse
from pathlib import Path

from sapomdp.commands._output_paths import OutputKind, require_writable

NAME = "export-dataset"
HELP = (
    "Write the episodes of demo or teleop run directories as a learning dataset: Minari, "
    "LeRobot (v2.1: parquet + mp4) or robomimic (HDF5), with the operator's intent per step."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from sapomdp.datasets import DatasetFormat

    parser.add_argument(
        "run_dirs",
        type=Path,
        nargs="+",
        metavar="RUN_DIR",
        help="run directories of `sapomdp demo` or `sapomdp teleop` (sweeps keep no steps)",
    )
    parser.add_argument(
        "--format",
        required=True,
        choices=[f.value for f in DatasetFormat],
        help="minari: MINARI_DATASETS_PATH=OUT minari.load_dataset(...); lerobot: a v2.1 "
        "dataset directory; robomimic: OUT/sapomdp.hdf5",
    )
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")


def run(args: argparse.Namespace) -> int:
    from sapomdp.datasets import DatasetFormat, export_dataset

    require_writable("--out", args.out, OutputKind.DIRECTORY)
    fmt = DatasetFormat(args.format)
    result = export_dataset(args.run_dirs, fmt, args.out)
    videos = ""
    if result.recorded_videos:
        videos = f", {result.written_videos} of {result.recorded_videos} recorded videos"
        if result.written_videos < result.recorded_videos:
            videos += " (LeRobot keeps videos when every episode has one; robomimic, Minari none)"
    stopped = ""
    if result.interrupted:
        stopped = f", {result.interrupted} interrupted (exported as truncated)"
    print(
        f"{fmt.value}: {result.episodes} episodes, {result.steps} steps{videos}{stopped} "
        f"-> {result.path}"
    )
    return 0
