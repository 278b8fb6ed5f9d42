"""The robosuite task behind :class:`~sapomdp.robot.robosuite_arm.RobosuiteArm`.

A robosuite single arm (its model, meshes and default gripper) behind a table, as in robosuite's
``Lift`` task, with the scene's objects resting on the table as free bodies. Everything here is in
the simulator *world* frame (m): the table top is at ``TABLE_TOP_Z`` and centred on the world
origin; the robot base sits where the robot model's ``base_xpos_offset["table"]`` puts it
(:func:`table_base_world`).

This module imports robosuite at import time; :mod:`sapomdp.robot.robosuite_arm` imports it lazily.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from sapomdp.config import ObjectModel
from sapomdp.config import SceneObject as ObjectSpec
from sapomdp.errors import UserError
from sapomdp.robot.robosuite_runtime import import_robosuite

import_robosuite()

import robosuite.models.robots as robot_models  # noqa: E402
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
from sapomdp.robot.object_library import (  # noqa: E402
    LIBRARY_FILES,
    ModelObject,
    file_object,
    library_object,
)

#: A scene object: a robosuite object that says where it rests and where it is grasped.
SceneObject = BowlObject | SpoonObject | LemonObject | MarkerObject | ModelObject

#: Table size (x, y, thickness) and top height in the world frame, m (robosuite's Lift values).
TABLE_FULL_SIZE = (0.8, 0.8, 0.05)
TABLE_TOP_Z = 0.8


def table_base_world(robot: str) -> tuple[float, float, float]:
    """Where robosuite puts ``robot``'s base for this table (its model's
    ``base_xpos_offset["table"]``), world frame, m."""
    model = getattr(robot_models, robot)()
    x, y, z = model.base_xpos_offset["table"](TABLE_FULL_SIZE[0])
    return (float(x), float(y), float(z))


#: Clear table kept between the footprints of neighbouring objects, m.
FOOTPRINT_GAP = 0.004
#: The smallest room an object can be built for and still be grasped, m: the compact spoon's
#: handle then still reaches its neck (a compact lemon is 1.9 cm wide, over the Rethink fingers'
#: 1.3 cm fully closed).
MIN_ROOM = 0.016
#: The largest compact bowl's rim radius, m: the open fingers (5.9 cm apart) still pass it.
_COMPACT_BOWL_MAX_RADIUS = 0.026


def object_rooms(
    positions_world: Mapping[str, tuple[float, float, float]], full_footprints: Mapping[str, float]
) -> dict[str, float]:
    """Each object's room on the table, m: the footprint radius it may have so that no two
    footprints overlap or come closer than :data:`FOOTPRINT_GAP`. An object whose full model
    (footprint radius ``full_footprints[name]``, m) keeps that gap to every neighbour's full model
    gets infinite room (it stays as it is); another gets, from each neighbour, the distance less
    the gap less that neighbour's footprint if the neighbour stays full size, else half the
    distance less the gap, and the least of these.

    Raises:
        UserError: two objects are so close that an object's room is below :data:`MIN_ROOM`
            (nothing left to grasp).
    """

    def apart(a: str, b: str) -> float:
        (ax, ay, _), (bx, by, _) = positions_world[a], positions_world[b]
        return math.hypot(ax - bx, ay - by) - FOOTPRINT_GAP

    names = list(positions_world)
    fits = {
        a: all(full_footprints[a] + full_footprints[b] <= apart(a, b) for b in names if b != a)
        for a in names
    }
    rooms: dict[str, float] = {}
    for a in names:
        room, nearest = math.inf, ""
        if not fits[a]:
            for b in names:
                if b != a:
                    share = apart(a, b) - full_footprints[b] if fits[b] else apart(a, b) / 2.0
                    if share < room:
                        room, nearest = share, b
        if room < MIN_ROOM:
            distance = apart(a, nearest) + FOOTPRINT_GAP
            raise UserError(
                f"scene objects {a!r} and {nearest!r} are {100 * distance:.1f} cm apart; the "
                f"robosuite scene needs at least {100 * (2 * MIN_ROOM + FOOTPRINT_GAP):.1f} cm "
                "between object centres"
            )
        rooms[a] = room
    return rooms


def _auto_model(name: str) -> ObjectModel:
    """The shipped model a name asks for: bowl, spoon or lemon if it contains one, else cube."""
    key = name.lower()
    return next(
        (m for m in (ObjectModel.BOWL, ObjectModel.SPOON, ObjectModel.LEMON) if m.value in key),
        ObjectModel.CUBE,
    )


def make_scene_object(
    name: str, room_m: float = math.inf, spec: ObjectSpec | None = None
) -> SceneObject:
    """The robosuite object for a scene object (its config ``spec``; without one, as
    ``model = "auto"``): ``bowl``, ``spoon``, ``lemon`` and ``cube`` are the shipped models
    (``auto`` picks one by the name), ``bread`` .. ``bottle`` robosuite's library, ``file`` the
    user's MJCF or mesh (:mod:`sapomdp.robot.object_library`). A shipped model that needs
    more table than ``room_m`` (its footprint radius, m; see :func:`object_rooms`) is built
    compact to fit it: a dip bowl, a salt spoon, a lime-sized lemon, a smaller cube (their
    ``compact`` constructors), so that no two objects start inside each other.

    Raises:
        UserError: a library or file model (never built compact) needs more than ``room_m``, or
            its file does not load.
    """
    source = spec.source if spec is not None else ObjectModel.AUTO
    if source is ObjectModel.AUTO:
        source = _auto_model(name)
    if spec is not None and source is ObjectModel.FILE:
        model = file_object(name, Path(spec.file), spec.scale, spec.mass, spec.grasp_height)
    elif spec is not None and source in LIBRARY_FILES:
        model = library_object(name, source, spec.scale, spec.mass, spec.grasp_height)
    else:
        return _shipped_object(name, source, room_m)
    if model.footprint_radius_m > room_m:
        raise UserError(
            f"scene object {name!r} ({source.value}) needs {100 * model.footprint_radius_m:.1f} cm "
            f"of table around its centre but its neighbours leave {100 * room_m:.1f} cm; move "
            "the objects apart or scale it down"
        )
    return model


def _shipped_object(name: str, source: ObjectModel, room_m: float) -> SceneObject:
    full: SceneObject
    if source is ObjectModel.BOWL:
        full = BowlObject(name)
        if full.footprint_radius_m > room_m:
            return BowlObject.compact(name, min(room_m, _COMPACT_BOWL_MAX_RADIUS))
        return full
    if source is ObjectModel.SPOON:
        full = SpoonObject(name)
        return SpoonObject.compact(name, room_m) if full.footprint_radius_m > room_m else full
    if source is ObjectModel.LEMON:
        full = LemonObject(name)
        return LemonObject.compact(name, room_m) if full.footprint_radius_m > room_m else full
    full = MarkerObject(name)
    return MarkerObject.compact(name, room_m) if full.footprint_radius_m > room_m else full


class SapomdpTableEnv(ManipulationEnv):
    """A robosuite arm + table + free objects; no reward, never done (the caller ends episodes).

    Each object starts at rest on the table top below its given position: at the given x and y,
    its body origin ``rest_height_m`` above the table (the given z is not used), built compact
    where its neighbours leave it too little table (:func:`make_scene_object`). A reset
    (``sim.reset``) puts the objects back there.

    Args:
        object_positions_world: object name → centre position in the world frame, m.
        object_specs: object name → its config entry (model, file, scale, mass, grasp height);
            an object without one is ``model = "auto"``.
        **kwargs: passed to :class:`robosuite.environments.manipulation.ManipulationEnv`.
    """

    def __init__(
        self,
        object_positions_world: Mapping[str, tuple[float, float, float]],
        object_specs: Mapping[str, ObjectSpec] | None = None,
        **kwargs: Any,
    ) -> None:
        self.object_positions_world = dict(object_positions_world)
        self.object_specs = dict(object_specs or {})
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
        specs = self.object_specs
        full = {
            name: make_scene_object(name, spec=specs.get(name)).footprint_radius_m
            for name in self.object_positions_world
        }
        rooms = object_rooms(self.object_positions_world, full)
        for name, pos in self.object_positions_world.items():
            obj = make_scene_object(name, rooms[name], specs.get(name))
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
