"""``sapomdp benchmark SUITE``: run a benchmark suite (families × operators × methods, paired on
the same layouts), resumable, locally or on Ray, and write its paired report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sapomdp.benchmarks.planning.report import run_benchmark
from sapomdp.commands._backend_args import add_backend_arguments
from sapomdp.commands._output_paths import OutputKind, require_writable
from sapomdp.experiments.backends import BackendKind, require_backend
from sapomdp.resources import ConfigKind, available

NAME = "benchmark"
HELP = (
    "Run a benchmark suite (families × operators × methods; rerun to resume) and write its "
    "paired report (exact McNemar, Wilcoxon) with figures."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "suite",
        help="suite: a TOML path or a shipped name ("
        + ", ".join(available(ConfigKind.BENCHMARKS))
        + ")",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="output directory: results.csv, benchmark.md/.json, figures "
        "(default runs/benchmarks/<suite>)",
    )
    add_backend_arguments(parser)
    parser.add_argument(
        "--report-only",
        action="store_true",
        help="do not run episodes; report the episodes finished so far",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress line")


def run(args: argparse.Namespace) -> int:
    out = args.out if args.out is not None else Path("runs") / "benchmarks" / Path(args.suite).stem
    require_writable("--out", out, OutputKind.DIRECTORY)
    require_backend(BackendKind(args.backend))
    outcome = run_benchmark(
        args.suite,
        out,
        backend=BackendKind(args.backend),
        workers=args.workers,
        address=args.address,
        progress=not args.quiet,
        report_only=args.report_only,
    )
    if outcome.sweep is not None:
        s = outcome.sweep
        print(
            f"sapomdp benchmark: {s.configurations} configurations, {s.episodes} episodes "
            f"({s.skipped} already done, {s.ran} run in {s.elapsed_s:.1f} s)",
            file=sys.stderr,
        )
    print(f"report: {outcome.report}")
    return 0
