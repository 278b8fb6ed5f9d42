"""``sapomdp report RESULTS.csv``: statistics table and plots of a sweep's results."""

from __future__ import annotations

import argparse
from pathlib import Path

from sapomdp.experiments.report.write import write_report

NAME = "report"
HELP = "Summarize sweep results: report.md (means with t and Wilson intervals), report.json, plots."


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("results", type=Path, help="results CSV written by sapomdp sweep")
    parser.add_argument(
        "--out", type=Path, default=None, help="output directory (default: beside the CSV)"
    )


def run(args: argparse.Namespace) -> int:
    report = write_report(args.results, args.out)
    print(f"report: {report}")
    return 0
