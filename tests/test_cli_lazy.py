"""The CLI imports only the subcommand it runs, and every subcommand is named after its module."""

from __future__ import annotations

import importlib
import subprocess
import sys

from sapomdp.cli import COMMAND_MODULES, build_parser, command_name


def test_every_module_defines_the_subcommand_named_after_it() -> None:
    for module_name in COMMAND_MODULES:
        assert command_name(module_name) == importlib.import_module(module_name).NAME


def test_the_full_parser_lists_every_subcommand() -> None:
    help_text = build_parser().format_help()
    for module_name in COMMAND_MODULES:
        assert command_name(module_name) in help_text


def test_running_one_subcommand_imports_no_other() -> None:
    code = (
        "import sys\n"
        "from sapomdp.cli import build_parser\n"
        "build_parser(['solve', '--help-not-parsed'])\n"
        "from sapomdp.cli import COMMAND_MODULES\n"
        "print(sorted(m for m in sys.modules if m in COMMAND_MODULES))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "['sapomdp.commands.solve']"


def test_a_misspelt_subcommand_lists_the_valid_ones() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "sapomdp.cli", "demoo"], capture_output=True, text=True
    )
    assert out.returncode == 2
    assert "invalid choice: 'demoo'" in out.stderr
    assert "demo" in out.stderr and "export-bag" in out.stderr
    assert "Traceback" not in out.stderr
