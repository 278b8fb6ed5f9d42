"""``sapomdp report RESULTS.csv``: statistics table and plots of a sweep's results."""

from __future__ import annotations

import argparse
from pathlib import Path

from sapomdp.commands._output_paths import OutputKind, require_writable
from sapomdp.reports.write import write_report

NAME = "report"
HELP = "Summarize sweep results: report.md (means with t and Wilson intervals), report.json, plots."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("results", type=Path, help="results CSV written by sapomdp sweep")
    parser.add_argument(
        "--out", type=Path, default=None, help="output directory (default: beside the CSV)"
    )


def run(args: argparse.Namespace) -> int:
    out = args.out if args.out is not None else args.results.parent
    require_writable("--out" if args.out is not None else "RESULTS", out, OutputKind.DIRECTORY)
    report = write_report(args.results, out)
    print(f"report: {report}")
    return 0
