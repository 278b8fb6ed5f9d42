"""``sapomdp sweep SPEC.toml``: run a parameter sweep, resumable, locally or on Ray."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sapomdp.commands._backend_args import add_backend_arguments
from sapomdp.commands._output_paths import OutputKind, require_writable
from sapomdp.experiments.backends import BackendKind, require_backend
from sapomdp.experiments.sweep import default_results_path, run_sweep

NAME = "sweep"
HELP = "Run a sweep spec (grid/random over config keys × seeds); rerun to resume."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "spec", help="sweep spec: a TOML path or a shipped name (example, beta, scenarios, ...)"
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="results CSV; curves go to OUT.curves.jsonl (default runs/sweeps/<spec>.csv)",
    )
    add_backend_arguments(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress line")


def run(args: argparse.Namespace) -> int:
    out = args.out if args.out is not None else default_results_path(Path(args.spec))
    require_writable("--out", out, OutputKind.FILE)
    require_backend(BackendKind(args.backend))
    outcome = run_sweep(
        args.spec,
        out,
        backend=BackendKind(args.backend),
        workers=args.workers,
        address=args.address,
        progress=not args.quiet,
    )
    print(
        f"sapomdp sweep: {outcome.configurations} configurations, {outcome.episodes} episodes "
        f"({outcome.skipped} already done, {outcome.ran} run in {outcome.elapsed_s:.1f} s)",
        file=sys.stderr,
    )
    print(f"results: {outcome.results}")
    print(f"curves: {outcome.curves}")
    print(f"spec id: {outcome.spec_id}")
    return 0
