"""``sapomdp study``: within-subject user studies.

``sapomdp study run PROTOCOL --participant ID (--input viewer|terminal | --simulate KIND)
--out DIR`` runs one participant through the protocol's conditions in counterbalanced order
(rerun the same command to resume); ``sapomdp study report DIR`` writes ``report.md``,
``report.json`` and plots into the study directory.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path
from typing import TextIO

from sapomdp.autonomy.config import OperatorKind
from sapomdp.commands._output_paths import OutputKind, require_writable
from sapomdp.errors import UserError
from sapomdp.resources import ConfigKind, available
from sapomdp.studies.drivers import Driver, PersonDriver, SimulatedDriver, StudyIO
from sapomdp.studies.person import ParticipantInput
from sapomdp.studies.report import write_report
from sapomdp.studies.runner import run_study

NAME = "study"
HELP = "Run a participant through a user-study protocol (resumable), or report a study."


def _add_run(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "protocol",
        help="study protocol: a TOML path or a shipped name ("
        + ", ".join(available(ConfigKind.STUDIES))
        + ")",
    )
    parser.add_argument(
        "--participant",
        required=True,
        metavar="ID",
        help="pseudonymous participant ID with a digit, e.g. P01 (never a name)",
    )
    parser.add_argument(
        "--index",
        type=int,
        default=None,
        help="Latin-square index (default: the smallest index not yet taken in the study)",
    )
    how = parser.add_mutually_exclusive_group()
    how.add_argument(
        "--input",
        choices=[s.value for s in ParticipantInput],
        default=None,
        help="a person drives: keys from the MuJoCo viewer (default) or this terminal",
    )
    how.add_argument(
        "--simulate",
        metavar="OPERATOR",
        default=None,
        help="a simulated operator drives (operator.kind: "
        + ", ".join(k.value for k in OperatorKind)
        + "); questionnaires are recorded as not asked unless --answers is given",
    )
    parser.add_argument(
        "--answers",
        default=None,
        metavar="FILE",
        help="scripted questionnaire answers, one per line in the order asked ('-' = stdin); "
        "with --simulate the questionnaires are then asked",
    )
    parser.add_argument("--out", type=Path, required=True, help="the study directory")


def _add_report(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("study_dir", type=Path, help="a study directory (holds manifest.json)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="study_command", metavar="{run,report}", required=True)
    run_help = "run or resume one participant through a protocol (rerun the command to resume)"
    _add_run(sub.add_parser("run", help=run_help, description=run_help))
    report_help = "write report.md, report.json and plots into a study directory"
    _add_report(sub.add_parser("report", help=report_help, description=report_help))


def _driver(args: argparse.Namespace) -> Driver:
    if args.simulate is not None:
        return SimulatedDriver(args.simulate)
    return PersonDriver(ParticipantInput(args.input or ParticipantInput.VIEWER.value))


def _answers(args: argparse.Namespace, stack: contextlib.ExitStack) -> TextIO | None:
    """The ``--answers`` stream (``-``: stdin), closed with ``stack``."""
    if args.answers is None:
        return None
    if args.answers == "-":
        return sys.stdin
    try:
        return stack.enter_context(Path(args.answers).open(encoding="utf-8"))
    except OSError as exc:
        raise UserError(f"--answers {args.answers}: cannot read ({exc.strerror})") from None


def _run(args: argparse.Namespace) -> int:
    require_writable("--out", args.out, OutputKind.DIRECTORY)
    with contextlib.ExitStack() as stack:
        outcome = run_study(
            args.protocol,
            args.participant,
            args.out,
            _driver(args),
            StudyIO(sys.stdin, sys.stdout, _answers(args, stack)),
            index=args.index,
        )
    print(
        f"sapomdp study: participant {outcome.participant.id}: {outcome.ran} trials run, "
        f"{outcome.skipped} already finished, {outcome.moved_aside} interrupted kept aside",
        file=sys.stderr,
    )
    print(f"manifest: {outcome.study_dir / 'manifest.json'}")
    return 0


def _report(args: argparse.Namespace) -> int:
    require_writable("STUDY_DIR", args.study_dir, OutputKind.DIRECTORY)
    report = write_report(args.study_dir)
    print(f"report: {report}")
    return 0


def run(args: argparse.Namespace) -> int:
    return _run(args) if args.study_command == "run" else _report(args)
