"""``sapomdp bench``: POMCP speed and decision quality against pomdp-py, belief-update and
solver timings, the closed loop's real-time factor (see :mod:`sapomdp.benchmarks.speed`)."""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from pathlib import Path

from sapomdp.commands._output_paths import OutputKind, require_writable
from sapomdp.errors import UserError

NAME = "bench"
HELP = "Benchmark planning speed and quality (sapomdp numba/python vs pomdp-py); Markdown table."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quick", action="store_true", help="smaller sizes; 1-2 minutes")
    parser.add_argument("--json", type=Path, default=None, metavar="PATH", help="write results")


def run(args: argparse.Namespace) -> int:
    if args.json is not None:
        require_writable("--json", args.json, OutputKind.FILE)
    if importlib.util.find_spec("pomdp_py") is None:
        raise UserError("the bench compares against pomdp-py: pip install 'sapomdp[bench]'")
    from sapomdp.benchmarks.speed.markdown import markdown
    from sapomdp.benchmarks.speed.run import run_bench

    result = run_bench(args.quick, progress=lambda msg: print(msg, file=sys.stderr, flush=True))
    print(markdown(result))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    return 0
