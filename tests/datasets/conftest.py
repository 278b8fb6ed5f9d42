"""Real run directories to export: a kinematic demo (simulated switching operator, POMCP) and
a two-episode teleop session driven by injected key presses (no keyboard here)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from sapomdp.assembly import make_arm, run_config
from sapomdp.experiments.scenarios import load_scenario
from sapomdp.robot.gl_backend import select_gl_backend
from sapomdp.teleop.keymap import Action
from sapomdp.teleop.session import TeleopSession

# MuJoCo fixes its OpenGL backend when first imported; choose an offscreen one first.
if "MUJOCO_GL" not in os.environ:
    select_gl_backend()

KINEMATIC = 'episode.backend="kinematic"'


@pytest.fixture(scope="session")
def demo_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("demo") / "run"
    run_config(load_scenario("paper", [KINEMATIC]), out)
    return out


@pytest.fixture(scope="session")
def teleop_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("teleop") / "run"
    config = load_scenario("paper", [KINEMATIC, 'planner.kind="hindsight"'])
    session = TeleopSession(config, make_arm(config), out)
    for action in [Action.MOVE_POS_Y, Action.MOVE_POS_X, Action.MOVE_NEG_Z]:
        session.handle(action)
        for _ in range(4):
            session.step()
    session.handle(Action.RESET)
    for _ in range(3):
        session.handle(Action.MOVE_NEG_Y)
        session.step()
    session.close()
    return out


@pytest.fixture(scope="session")
def teleop_grasp_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A teleop episode started over the lemon that ends with the grasp key."""
    out = tmp_path_factory.mktemp("teleop-grasp") / "run"
    config = load_scenario("paper", [KINEMATIC, "scene.ee_start=[0.7, 0.16, 0.885]"])
    session = TeleopSession(config, make_arm(config), out)
    session.step()
    session.handle(Action.GRASP)
    session.step()
    session.close()
    return out
