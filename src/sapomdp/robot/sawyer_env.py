"""The robosuite task behind :class:`~sapomdp.robot.sawyer.RobosuiteSawyerArm`.

A Sawyer (robosuite's model, meshes and Rethink gripper) behind a table, as in robosuite's
``Lift`` task, with the scene's objects resting on the table as free bodies. Everything here is in
the simulator *world* frame (m): the table top is at ``TABLE_TOP_Z`` and centred on the world
origin; the robot base sits at ``SAWYER_BASE_X_WORLD``.

This module imports robosuite at import time; :mod:`sapomdp.robot.sawyer` imports it lazily.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping
from typing import Any

import numpy as np

from sapomdp.robot.robosuite_runtime import import_robosuite

import_robosuite()

from robosuite.environments.manipulation.manipulation_env import ManipulationEnv  # noqa: E402
from robosuite.models.arenas import TableArena  # noqa: E402
from robosuite.models.tasks import ManipulationTask  # noqa: E402
from robosuite.utils.mjcf_utils import array_to_string  # noqa: E402

from sapomdp.robot.kitchen_objects import (  # noqa: E402
    BowlObject,
    LemonObject,
    MarkerObject,
    SpoonObject,
)

#: A scene object: a robosuite object that says where it rests and where it is grasped.
SceneObject = BowlObject | SpoonObject | LemonObject | MarkerObject

#: Table size (x, y, thickness) and top height in the world frame, m (robosuite's Lift values).
TABLE_FULL_SIZE = (0.8, 0.8, 0.05)
TABLE_TOP_Z = 0.8
#: World x of the Sawyer base for this table: robosuite's ``base_xpos_offset["table"]``.
SAWYER_BASE_X_WORLD = -0.16 - TABLE_FULL_SIZE[0] / 2.0


def make_scene_object(name: str) -> SceneObject:
    """The robosuite object for a scene object name: ``bowl``, ``spoon`` and ``lemon`` get their
    models; any other name gets a small grey cube marker."""
    key = name.lower()
    if "bowl" in key:
        return BowlObject(name)
    if "spoon" in key:
        return SpoonObject(name)
    if "lemon" in key:
        return LemonObject(name)
    return MarkerObject(name)


class SapomdpTableEnv(ManipulationEnv):
    """Sawyer + table + free objects; no reward, never done (the caller ends episodes).

    Each object starts at rest on the table top below its given position: at the given x and y,
    its body origin ``rest_height_m`` above the table (the given z is not used). A reset
    (``sim.reset``) puts the objects back there.

    Args:
        object_positions_world: object name → centre position in the world frame, m.
        **kwargs: passed to :class:`robosuite.environments.manipulation.ManipulationEnv`.
    """

    def __init__(
        self, object_positions_world: Mapping[str, tuple[float, float, float]], **kwargs: Any
    ) -> None:
        self.object_positions_world = dict(object_positions_world)
        self.scene_objects: dict[str, SceneObject] = {}
        super().__init__(**kwargs)

    def _load_model(self) -> None:
        super()._load_model()
        robot_model = self.robots[0].robot_model
        robot_model.set_base_xpos(robot_model.base_xpos_offset["table"](TABLE_FULL_SIZE[0]))
        arena = TableArena(
            table_full_size=TABLE_FULL_SIZE,
            table_friction=(1.0, 5e-3, 1e-4),
            table_offset=np.array((0.0, 0.0, TABLE_TOP_Z)),
        )
        arena.set_origin([0, 0, 0])
        self.scene_objects = {}
        for name, pos in self.object_positions_world.items():
            obj = make_scene_object(name)
            start = (pos[0], pos[1], TABLE_TOP_Z + obj.rest_height_m)
            obj.get_obj().set("pos", array_to_string(np.asarray(start, dtype=np.float64)))
            self.scene_objects[name] = obj
        self.model = ManipulationTask(
            mujoco_arena=arena,
            mujoco_robots=[robot.robot_model for robot in self.robots],
            mujoco_objects=list(self.scene_objects.values()),
        )

    def _setup_observables(self) -> OrderedDict[str, Any]:
        # No observables: the arm reads positions from the simulation directly, and skipping
        # robosuite's per-substep sensor updates keeps the control loop fast.
        return OrderedDict()

    def reward(self, action: Any = None) -> float:
        return 0.0

    def _check_success(self) -> bool:
        return False
