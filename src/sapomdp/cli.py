"""The ``sapomdp`` command line: parses arguments and hands them to the library.

Bad input (any :class:`~sapomdp.errors.UserError`) is reported on one line with exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from types import ModuleType

from sapomdp import __version__
from sapomdp.errors import UserError

#: Subcommand modules, in the order ``sapomdp --help`` lists them.
COMMAND_MODULES: tuple[str, ...] = (
    "sapomdp.commands.demo",
    "sapomdp.commands.teleop",
    "sapomdp.commands.solve",
    "sapomdp.commands.evaluate",
    "sapomdp.commands.ros",
    "sapomdp.commands.export_bag",
    "sapomdp.commands.export_dataset",
    "sapomdp.commands.view",
    "sapomdp.commands.tree",
    "sapomdp.commands.sweep",
    "sapomdp.commands.report",
    "sapomdp.commands.study",
    "sapomdp.commands.benchmark",
    "sapomdp.commands.scaling",
    "sapomdp.commands.bench",
)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def command_name(module_name: str) -> str:
    """The subcommand a module of :data:`COMMAND_MODULES` defines (``export_bag``: export-bag)."""
    return module_name.rsplit(".", 1)[-1].replace("_", "-")


def _requested_command(argv: Sequence[str]) -> str | None:
    """The subcommand named on the command line, or ``None`` (``--help``, ``--version``, a typo)."""
    names = {command_name(m) for m in COMMAND_MODULES}
    for arg in argv:
        if not arg.startswith("-"):
            return arg if arg in names else None
        if arg in ("-h", "--help", "--version"):
            return None
    return None


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser. Given the command line, it imports only the subcommand named there
    (each subcommand's module pulls in its own part of the library: importing all of them costs
    seconds); otherwise every subcommand, for ``sapomdp --help``."""
    requested = _requested_command(argv) if argv is not None else None
    parser = _Parser(prog="sapomdp", description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--version", action="version", version=f"sapomdp {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module_name in COMMAND_MODULES:
        name = command_name(module_name)
        if requested is not None and name != requested:
            sub.add_parser(name)  # listed among the choices, never parsed
            continue
        module: ModuleType = importlib.import_module(module_name)
        cmd = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(cmd)
        cmd.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    arguments = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(arguments)
    args = parser.parse_args(arguments)
    try:
        return int(args._run(args))
    except UserError as exc:
        print(f"sapomdp {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sapomdp {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
