"""``sapomdp ros --config`` takes what every other command takes: a shipped scenario name (its
help says so) or a scenario file with ``base = ...``, loaded by the same scenario loader."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sapomdp.config import load
from sapomdp.config.scenarios import resolve_scenario_path
from tests.ros.conftest import NodeProcess, RosMaster, run_probe

#: Needs a real roscore (scripts/install-system-deps.sh installs ros-core).
pytestmark = pytest.mark.slow


def _config_arg(kind: str, tmp_path: Path) -> str:
    if kind == "name":
        return "clutter"
    scenario = tmp_path / "my_clutter.toml"
    base = resolve_scenario_path("clutter")
    scenario.write_text(f'base = "{base}"\n\n[episode]\nseed = 3\n', encoding="utf-8")
    return str(scenario)


@pytest.mark.parametrize("kind", ["name", "file with base"])
def test_the_node_runs_a_shipped_scenario(ros_master: RosMaster, tmp_path: Path, kind: str) -> None:
    clutter = load("clutter")
    lemon = next(o.position for o in clutter.scene.objects if o.name == "lemon")
    target = ",".join(f"{v:.3f}" for v in (lemon[0], lemon[1], lemon[2] + 0.05))
    node = NodeProcess(
        ros_master,
        tmp_path / "node.log",
        "--config",
        _config_arg(kind, tmp_path),
        "--backend",
        "kinematic",
        "--true-goal",
        "lemon",
    )
    try:
        done = run_probe(ros_master, "--target", target, "--goal", "lemon", "--threshold", "0.5")
        assert done.stdout.strip(), (done.stderr, node.text())
        result = json.loads(done.stdout.strip().splitlines()[-1])
        assert done.returncode == 0, (result, node.text())
        objects = sorted(
            (m for m in result["markers"] if m["ns"] == "objects"), key=lambda m: m["id"]
        )
        published = [v for m in objects for v in m["position"]]
        assert published == pytest.approx([v for o in clutter.scene.objects for v in o.position])
        assert node.interrupt() == 0, node.text()
    finally:
        node.kill()
