"""One config loader: :func:`sapomdp.config.load` for TOML files and scenario names and
:func:`sapomdp.config.read_run_config` for a run's ``config.json``; no other module defines a
loader, parses ``config.json`` by hand, or reads a scenario's TOML."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "sapomdp"
CONFIG = SRC / "config"
#: Names a second loader would have (the ones removed, and any like them).
LOADER_NAME = re.compile(r"^_?(load_(config|scenario)\w*|read_(run_)?config\w*|recorded_config)$")
#: The one writer of config.json: the run directory.
WRITER = SRC / "autonomy" / "run_directory.py"


def _outside_config() -> list[Path]:
    return sorted(
        p for p in SRC.rglob("*.py") if CONFIG not in p.parents and "__pycache__" not in p.parts
    )


def _names(tree: ast.AST) -> set[str]:
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            out.add(node.id)
        elif isinstance(node, ast.Attribute):
            out.add(node.attr)
        elif isinstance(node, ast.alias):
            out.add(node.asname or node.name.split(".")[-1])
    return out


def _calls(tree: ast.AST) -> set[str]:
    """``json.loads``, ``tomllib.load``, ``config_from_mapping``: the functions a module calls."""
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name):
                out.add(f"{f.value.id}.{f.attr}")
            elif isinstance(f, ast.Name):
                out.add(f.id)
    return out


def test_the_config_package_defines_the_loaders() -> None:
    from sapomdp.config import load, read_run_config

    assert load.__module__ == read_run_config.__module__ == "sapomdp.config.loading"


@pytest.mark.parametrize("path", _outside_config(), ids=lambda p: str(p.relative_to(SRC)))
def test_no_other_module_loads_a_config(path: Path) -> None:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    where = path.relative_to(SRC)
    defined = [
        n.name
        for n in ast.walk(tree)
        if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef) and LOADER_NAME.match(n.name)
    ]
    assert not defined, f"{where} defines a config loader {defined}; use sapomdp.config.load"
    calls = _calls(tree)
    parses_json = bool({"json.load", "json.loads"} & calls)
    assert not (parses_json and "config_from_mapping" in calls), (
        f"{where} parses JSON into a config; use sapomdp.config.read_run_config"
    )
    if path != WRITER:
        assert "CONFIG_FILE" not in _names(tree), (
            f"{where} opens config.json itself; use sapomdp.config.read_run_config"
        )
    # A sweep spec, a study protocol or a benchmark suite is TOML too; a module that reads one
    # and builds configs must take the scenario's tables from sapomdp.config.scenarios.
    reads_toml = bool({"tomllib.load", "tomllib.loads"} & calls)
    scenario_parts = {"SAConfig", "config_from_mapping"} & _names(tree)
    assert not (reads_toml and "read_scenario_mapping" not in _names(tree) and scenario_parts), (
        f"{where} reads TOML into a config; use sapomdp.config.load"
    )
