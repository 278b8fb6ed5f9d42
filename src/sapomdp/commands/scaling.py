"""``sapomdp scaling --out DIR``: decision quality and time per decision and per belief update
at a fixed time per decision as the number of objects grows, 2D and 3D (resumable)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sapomdp.benchmarks.planning.scaling import (
    SIZES,
    ScalingSettings,
    run_scaling,
    write_scaling_report,
)
from sapomdp.commands._output_paths import OutputKind, require_writable

NAME = "scaling"
HELP = (
    "Decision quality (success, wrong grasps, inputs) at a fixed time per decision as objects "
    "grow, 2D and 3D, with ms per decision and per belief update (time-based; resumable)."
)


def _sizes(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a comma-separated list of numbers of objects, e.g. 3,10,30"
        ) from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, required=True, help="output directory")
    parser.add_argument(
        "--sizes",
        type=_sizes,
        default=SIZES,
        help="numbers of objects, comma-separated (default " + ",".join(map(str, SIZES)) + ")",
    )
    parser.add_argument("--layouts", type=int, default=8, help="tables per size (default 8)")
    parser.add_argument(
        "--decision-s", type=float, default=0.1, help="POMCP's time per decision, s (default 0.1)"
    )
    parser.add_argument(
        "--report-only", action="store_true", help="report the finished episodes, run none"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress lines")


def run(args: argparse.Namespace) -> int:
    settings = ScalingSettings(args.sizes, args.layouts, args.decision_s)
    require_writable("--out", args.out, OutputKind.DIRECTORY)
    if not args.report_only:
        progress = None if args.quiet else (lambda m: print(m, file=sys.stderr, flush=True))
        run_scaling(settings, args.out, progress)
    print(f"report: {write_scaling_report(settings, args.out)}")
    return 0
