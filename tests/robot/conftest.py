"""One simulated Sawyer per test module (building robosuite's scene takes a few seconds)."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from sapomdp.robot.gl_backend import select_gl_backend

# MuJoCo fixes its OpenGL backend when first imported; choose one for offscreen rendering before
# any test module can import it.
if "MUJOCO_GL" not in os.environ:
    select_gl_backend()

PAPER_OBJECTS = {
    "bowl": (0.62, -0.15, 0.83),
    "spoon": (0.48, 0.20, 0.808),
    "lemon": (0.70, 0.16, 0.835),
}


@pytest.fixture(scope="module")
def sawyer() -> Iterator[object]:
    from sapomdp.robot.robosuite_arm import RobosuiteArm

    arm = RobosuiteArm(PAPER_OBJECTS, render_size=(320, 240))
    yield arm
    arm.close()


@pytest.fixture
def paper_config_path() -> Path:
    return Path(__file__).resolve().parents[2] / "configs" / "paper.toml"
