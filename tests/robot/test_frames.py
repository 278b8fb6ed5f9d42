"""World ↔ workspace frame mapping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sapomdp.robot.frames import WorkspaceFrame
from sapomdp.robot.robosuite_arm import TABLE_FRAME, table_frame

coord = st.floats(min_value=-5.0, max_value=5.0, allow_nan=False)
points = st.tuples(coord, coord, coord)
P3 = tuple[float, float, float]


@given(p=points, origin=points, yaw=st.floats(min_value=-math.pi, max_value=math.pi))
def test_round_trip_points_and_vectors(
    p: tuple[float, float, float], origin: tuple[float, float, float], yaw: float
) -> None:
    frame = WorkspaceFrame(origin_world=origin, yaw=yaw)
    np.testing.assert_allclose(frame.to_workspace(frame.to_world(p)), p, atol=1e-9)
    np.testing.assert_allclose(frame.to_world(frame.to_workspace(p)), p, atol=1e-9)
    np.testing.assert_allclose(frame.vector_to_workspace(frame.vector_to_world(p)), p, atol=1e-9)


@given(p=points, q=points, yaw=st.floats(min_value=-math.pi, max_value=math.pi))
def test_distances_are_preserved(
    p: tuple[float, float, float], q: tuple[float, float, float], yaw: float
) -> None:
    frame = WorkspaceFrame(origin_world=(0.3, -0.2, 0.1), yaw=yaw)
    d_ws = np.linalg.norm(np.subtract(p, q))
    d_world = np.linalg.norm(frame.to_world(p) - frame.to_world(q))
    assert d_world == pytest.approx(d_ws, abs=1e-9)


def test_table_frame_is_a_shift_along_x() -> None:
    # Workspace origin on the floor below the arm's base (world x = -0.56); table top z = 0.8.
    np.testing.assert_allclose(TABLE_FRAME.to_world((0.0, 0.0, 0.0)), (-0.56, 0.0, 0.0))
    np.testing.assert_allclose(TABLE_FRAME.to_workspace((0.0, 0.0, 0.8)), (0.56, 0.0, 0.8))
    np.testing.assert_allclose(TABLE_FRAME.vector_to_world((0.01, 0.0, 0.0)), (0.01, 0, 0))


@pytest.mark.parametrize("robot", ["Sawyer", "Panda", "UR5e", "Kinova3", "IIWA", "Jaco"])
def test_each_arm_frame_comes_from_its_robosuite_model(robot: str) -> None:
    # robosuite puts every one of these arms' bases at the same place for the table.
    assert table_frame(robot) == TABLE_FRAME


def test_quarter_turn_yaw_maps_x_to_y() -> None:
    frame = WorkspaceFrame(origin_world=(1.0, 2.0, 3.0), yaw=math.pi / 2)
    np.testing.assert_allclose(frame.to_world((1.0, 0.0, 0.0)), (1.0, 3.0, 3.0), atol=1e-12)


def test_rejects_bad_input() -> None:
    with pytest.raises(ValueError, match="3 finite numbers"):
        WorkspaceFrame(origin_world=(0.0, 0.0, float("nan")))
    with pytest.raises(ValueError, match="3 finite numbers"):
        TABLE_FRAME.to_world((1.0, 2.0))


def test_the_configs_table_is_the_arms_table() -> None:
    """Families check their region against the table before any arm exists
    (``sapomdp.config.families``); it must be the table the arms derive from its frame."""
    from sapomdp.config.families import TABLE_TOP_WS
    from sapomdp.robot.robosuite_arm import TABLE_TOP_REGION_WS

    assert TABLE_TOP_WS == TABLE_TOP_REGION_WS
