"""The layers point down only: a module may import its own layer and the ones below it.

core (protocols, beliefs, metrics, simulate; pure NumPy) < solvers < problems < autonomy <
robot < assembly (the composition root) < teleop, ros, experiments, envs, explorer < studies,
benchmarks, datasets, reports < commands < cli.
``errors``, ``resources`` and ``registration`` (the Gymnasium ids) sit below everything.
``compiled`` (the compiled-model contract, numba) sits beside core, below solvers and problems;
core does not import it (core stays free of numba), and a model with a compiled form needs only
that contract, never the solvers.
Imports inside functions and under ``TYPE_CHECKING`` count too: a lazy import is still a dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "sapomdp"

LAYERS: dict[str, int] = {
    "errors": 0,
    "resources": 0,
    "registration": 0,
    "core": 1,
    "compiled": 1,
    "solvers": 2,
    "problems": 3,
    "autonomy": 4,
    "robot": 5,
    "assembly": 6,
    "teleop": 7,
    "ros": 7,
    "experiments": 7,
    "envs": 7,
    "explorer": 7,
    "studies": 8,
    "benchmarks": 8,
    "datasets": 8,
    "reports": 8,
    "commands": 9,
    "cli": 10,
    "__main__": 10,
    "__init__": 10,
}

#: third-party packages core may not import (it stays pure NumPy / SciPy)
CORE_FORBIDDEN = ("numba", "mujoco", "robosuite", "matplotlib", "rospy")


def _unit(module: str) -> str:
    """``sapomdp.autonomy.loop`` -> ``autonomy``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _imports(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.extend(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append(node.module)
            if node.module == "sapomdp":  # from sapomdp import x: a module, or __init__'s name
                out.extend(
                    f"sapomdp.{a.name}" if a.name in LAYERS else "sapomdp" for a in node.names
                )
    return out


def _modules() -> list[Path]:
    return sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)


def test_every_top_level_unit_has_a_layer() -> None:
    units = {p.relative_to(SRC).parts[0].removesuffix(".py") for p in _modules()}
    assert units <= set(LAYERS), f"give these a layer: {sorted(units - set(LAYERS))}"


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_imports_point_down(path: Path) -> None:
    own = path.relative_to(SRC).parts[0].removesuffix(".py")
    upward = [
        m for m in _imports(path) if m.startswith("sapomdp.") and LAYERS[_unit(m)] > LAYERS[own]
    ]
    assert not upward, f"{path.relative_to(SRC)} ({own}) imports a layer above it: {upward}"


@pytest.mark.parametrize("path", sorted((SRC / "core").rglob("*.py")), ids=lambda p: p.name)
def test_core_needs_no_simulator_or_compiler(path: Path) -> None:
    bad = [m for m in _imports(path) if m.split(".")[0] in CORE_FORBIDDEN]
    assert not bad, f"core/{path.name} imports {bad}"


def _is_under(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


@pytest.mark.parametrize("path", sorted((SRC / "core").rglob("*.py")), ids=lambda p: p.name)
def test_core_does_not_import_the_compiled_contract(path: Path) -> None:
    bad = [m for m in _imports(path) if _is_under(m, "sapomdp.compiled")]
    assert not bad, f"core/{path.name} imports the compiled contract (numba): {bad}"


def _compiled_model_modules() -> list[Path]:
    return [
        p
        for unit in ("problems", "autonomy")
        for p in sorted((SRC / unit).rglob("*.py"))
        if any(_is_under(m, "sapomdp.compiled") for m in _imports(p))
    ]


def test_the_compiled_models_are_found() -> None:
    names = {p.name for p in _compiled_model_modules()}
    assert {"tiger_compiled.py", "rocksample_compiled.py", "compiled_dynamics.py"} <= names


@pytest.mark.parametrize("path", _compiled_model_modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_compiled_models_need_only_the_contract(path: Path) -> None:
    solvers = [m for m in _imports(path) if _is_under(m, "sapomdp.solvers")]
    assert not solvers, f"{path.relative_to(SRC)} has a compiled form but imports {solvers}"
