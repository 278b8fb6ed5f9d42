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


def _load_commands() -> list[ModuleType]:
    return [importlib.import_module(name) for name in COMMAND_MODULES]


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sapomdp", description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--version", action="version", version=f"sapomdp {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module in _load_commands():
        cmd = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_arguments(cmd)
        cmd.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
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
