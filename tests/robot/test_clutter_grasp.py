"""The Sawyer grasps the lemon in the clutter layout, objects 3.8-5.6 cm apart, on MuJoCo's
contact physics alone: the objects are built to fit the table their neighbours leave them, so
none starts inside another (the full-size bowl is 17 cm wide; built as it was, it tipped over the
lemon at the first physics step and most grasps of the lemon failed to lift it)."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest

from sapomdp.config import SAConfig, load
from sapomdp.errors import UserError
from sapomdp.robot.robosuite_arm import RobosuiteArm
from sapomdp.robot.table_env import FOOTPRINT_GAP, MIN_ROOM, make_scene_object, object_rooms


@pytest.fixture(scope="module")
def clutter() -> SAConfig:
    return load("clutter")


def test_rooms_keep_footprints_apart(clutter: SAConfig) -> None:
    positions = {o.name: o.position for o in clutter.scene.objects}
    rooms = object_rooms(positions, _full_footprints(positions))
    built = {name: make_scene_object(name, rooms[name]) for name in positions}
    for a, b in [("bowl", "spoon"), ("bowl", "lemon"), ("spoon", "lemon")]:
        (ax, ay, _), (bx, by, _) = positions[a], positions[b]
        reach = built[a].footprint_radius_m + built[b].footprint_radius_m
        assert reach + FOOTPRINT_GAP <= math.hypot(ax - bx, ay - by) + 1e-12


def _full_footprints(positions: dict[str, tuple[float, float, float]]) -> dict[str, float]:
    return {name: make_scene_object(name).footprint_radius_m for name in positions}


@pytest.mark.parametrize("scenario", ["paper", "ambiguous", "n-objects-10"])
def test_objects_with_room_keep_their_full_size(scenario: str) -> None:
    positions = {o.name: o.position for o in load(scenario).scene.objects}
    rooms = object_rooms(positions, _full_footprints(positions))
    assert all(math.isinf(room) for room in rooms.values())


def test_only_the_crowded_object_is_built_compact() -> None:
    # a lemon 10 cm from the bowl's centre: the bowl (8.5 cm) and the lemon (4 cm) overlap; the
    # spoon far away keeps its full size
    positions = {"bowl": (0.0, 0.0, 0.8), "lemon": (0.10, 0.0, 0.8), "spoon": (0.0, 0.35, 0.8)}
    rooms = object_rooms(positions, _full_footprints(positions))
    assert math.isinf(rooms["spoon"])
    assert rooms["bowl"] == pytest.approx((0.10 - FOOTPRINT_GAP) / 2.0)


def test_objects_too_close_to_grasp_are_a_user_error() -> None:
    with pytest.raises(UserError, match=r"'bowl' and 'lemon' are 2\.0 cm apart"):
        positions = {"bowl": (0.0, 0.0, 0.8), "lemon": (0.02, 0.0, 0.8)}
        object_rooms(positions, _full_footprints(positions))


@pytest.fixture(scope="module")
def arm(clutter: SAConfig) -> Iterator[RobosuiteArm]:
    sawyer = RobosuiteArm.from_config(clutter)
    yield sawyer
    sawyer.close()


@pytest.mark.slow
def test_lemon_is_grasped_and_lifted_in_clutter(arm: RobosuiteArm, clutter: SAConfig) -> None:
    lemon = next(o.position for o in clutter.scene.objects if o.name == "lemon")
    hover = np.array([0.0, 0.0, clutter.scene.hover_height])
    arm.reset(np.asarray(lemon, dtype=np.float64) + hover)
    # every object rests upright where the layout put it (no pile)
    for o in clutter.scene.objects:
        rest = arm.frame.to_workspace(arm.object_position_world(o.name))
        np.testing.assert_allclose(rest[:2], o.position[:2], atol=0.003)
        assert arm.object_up_axis_world(o.name)[2] > 0.99
    bowl_before = arm.object_position_world("bowl")
    # the open fingers would come down on the compact bowl 3.8 cm away: the grasp turns them
    assert arm.grasp_turn_rad("lemon") != 0.0
    for _ in arm.grasp_steps("lemon"):
        pass
    outcome = arm.grasp_outcome()
    assert outcome.held
    assert outcome.lift_height_m is not None and outcome.lift_height_m >= 0.05
    # and the bowl stayed where it was (it once came up with the lemon, its rim pinched)
    np.testing.assert_allclose(arm.object_position_world("bowl"), bowl_before, atol=0.003)


@pytest.mark.parametrize("name", ["bowl", "spoon", "lemon", "cup"])
def test_every_compact_model_builds_down_to_the_smallest_room(name: str) -> None:
    obj = make_scene_object(name, MIN_ROOM)
    assert obj.footprint_radius_m <= MIN_ROOM + 1e-12
    assert obj.rest_height_m > 0.0
