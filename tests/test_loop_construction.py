"""One place constructs the shared-control loop: :meth:`sapomdp.autonomy.run.Run.loop`.

Every front end (``sapomdp demo``, sweeps, teleop, the ROS node, the Gymnasium environments,
the bench, the tests) gets its loop from ``build(config).loop()``, so a new part of the loop
is wired in once. Checked on the syntax trees of every Python file of the repository's code
and tests: a call of ``SharedControlLoop`` (by name, as an attribute, or under another name it
was imported as) anywhere else fails.
"""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SEARCHED = ("src", "tests", "benchmarks", "scripts")
#: the one module allowed to call the constructor
CONSTRUCTOR_HOME = Path("src/sapomdp/autonomy/run.py")
LOOP = "SharedControlLoop"


def _constructions(path: Path) -> list[int]:
    """Lines of ``path`` that call ``SharedControlLoop`` (or a name it was imported as)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = {LOOP}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            names |= {a.asname for a in node.names if a.name == LOOP and a.asname}
    lines = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        called = func.id if isinstance(func, ast.Name) else getattr(func, "attr", None)
        if called in names:
            lines.append(node.lineno)
    return lines


def _python_files() -> list[Path]:
    return sorted(p for d in SEARCHED for p in (REPO / d).rglob("*.py"))


def test_only_run_loop_constructs_the_shared_control_loop() -> None:
    found = {
        str(path.relative_to(REPO)): lines
        for path in _python_files()
        if (lines := _constructions(path))
    }
    assert found == {str(CONSTRUCTOR_HOME): found.get(str(CONSTRUCTOR_HOME), [])}, (
        f"SharedControlLoop is constructed outside {CONSTRUCTOR_HOME}: {found}; "
        "use build(config).loop()"
    )
    assert len(found.get(str(CONSTRUCTOR_HOME), [])) == 1


def test_the_check_sees_a_construction_under_any_name(tmp_path: Path) -> None:
    """The scan is not vacuous: direct, attribute and renamed calls are all found."""
    source = tmp_path / "example.py"
    source.write_text(
        "from sapomdp.autonomy.loop import SharedControlLoop as Loop\n"
        "import sapomdp.autonomy.loop as loop_module\n"
        "a = SharedControlLoop(1)\n"
        "b = loop_module.SharedControlLoop(2)\n"
        "c = Loop(3)\n"
        "d = SharedControlLoop\n"
    )
    assert _constructions(source) == [3, 4, 5]
