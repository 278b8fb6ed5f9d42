"""The Sawyer grasps and lifts the paper's objects on MuJoCo's contact physics alone."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from sapomdp.autonomy.grasp import GraspingArm, GraspPhase, GraspStep
from sapomdp.config import SAConfig, load
from sapomdp.robot.robosuite_arm import RobosuiteArm

pytestmark = pytest.mark.slow

PHASES = [GraspPhase.APPROACH, GraspPhase.DESCEND, GraspPhase.CLOSE, GraspPhase.LIFT]


@pytest.fixture(scope="module")
def paper() -> SAConfig:
    return load(Path(__file__).resolve().parents[2] / "configs" / "paper.toml", [])


@pytest.fixture(scope="module")
def arm(paper: SAConfig) -> Iterator[RobosuiteArm]:
    sawyer = RobosuiteArm.from_config(paper)
    yield sawyer
    sawyer.close()


def _goal_point(paper: SAConfig, name: str) -> np.ndarray:
    position = next(o.position for o in paper.scene.objects if o.name == name)
    return np.asarray(position, dtype=np.float64) + np.array([0.0, 0.0, paper.scene.hover_height])


def _phases(steps: list[GraspStep]) -> list[GraspPhase]:
    """The phases in the order they ran, each once."""
    return [s.phase for i, s in enumerate(steps) if i == 0 or steps[i - 1].phase != s.phase]


def test_implements_the_protocol(arm: RobosuiteArm) -> None:
    assert isinstance(arm, GraspingArm)
    with pytest.raises(KeyError, match="no object 'cup'"):
        arm.grasp_steps("cup")


@pytest.mark.parametrize("name", ["bowl", "spoon", "lemon"])
def test_grasps_and_lifts_each_object(arm: RobosuiteArm, paper: SAConfig, name: str) -> None:
    arm.reset(_goal_point(paper, name))
    steps = list(arm.grasp_steps(name))
    outcome = arm.grasp_outcome()
    assert _phases(steps) == PHASES
    assert len(steps) <= 60  # 6 s at 10 Hz
    assert outcome.object_name == name
    assert outcome.held
    assert outcome.lift_height_m is not None and outcome.lift_height_m >= 0.05
    # the fingers stopped on the object, not at their limits
    assert 0.2 < steps[-1].gripper_closure < 0.95
    # the gripper rose 10 cm from the grasp pose
    descended = next(s for s in steps if s.phase is GraspPhase.CLOSE).ee_position_ws
    assert steps[-1].ee_position_ws[2] - descended[2] == pytest.approx(0.10, abs=0.01)


def test_grasp_on_empty_table_holds_nothing(
    arm: RobosuiteArm, paper: SAConfig, monkeypatch: pytest.MonkeyPatch
) -> None:
    arm.reset(_goal_point(paper, "lemon"))
    beside = arm.grasp_point_ws("lemon") + np.array([-0.12, 0.0, 0.0])  # bare table
    monkeypatch.setattr(arm, "grasp_point_ws", lambda name: beside)
    steps = list(arm.grasp_steps("lemon"))
    outcome = arm.grasp_outcome()
    assert not outcome.held
    assert outcome.lift_height_m == pytest.approx(0.0, abs=0.005)
    assert steps[-1].gripper_closure > 0.95  # closed on air


def test_reset_after_a_grasp_restores_the_scene(arm: RobosuiteArm, paper: SAConfig) -> None:
    start = np.asarray(paper.scene.ee_start, dtype=np.float64)
    arm.reset(start)
    rest = {name: arm.object_position_world(name) for name in arm.objects_ws}
    arm.reset(_goal_point(paper, "lemon"))
    for _ in arm.grasp_steps("lemon"):
        pass
    assert arm.grasp_outcome().held
    # the live pose, not the configured one: the lemon is up in the gripper
    assert arm.object_positions_ws()["lemon"][2] > arm.objects_ws["lemon"][2] + 0.05
    arm.reset(start)
    with pytest.raises(RuntimeError, match="no finished grasp"):
        arm.grasp_outcome()
    assert arm.gripper_closure() < 0.02
    for name, position in rest.items():
        np.testing.assert_allclose(arm.object_position_world(name), position, atol=0.002)
