"""A simulated robosuite arm behind the :class:`~sapomdp.autonomy.arm.ArmBackend` protocol.

robosuite provides the arm (:class:`~sapomdp.config.RobotName`: Sawyer, Panda, UR5e,
Kinova3, IIWA, Jaco), its meshes and default gripper, and the operational-space controller (OSC,
position only, inside robosuite's ``BASIC`` composite controller). The scene — table, robosuite's
lemon, a bowl and a spoon built from primitives, or library and user objects — is
:class:`~sapomdp.robot.table_env.SapomdpTableEnv`.

Frames: the arm's public API is in the SAPOMDP workspace frame (m). :func:`table_frame` puts the
workspace origin on the floor directly below the arm's base (where robosuite's model puts it for
the table), axes aligned with robosuite's world (x away from the robot over the table, y left,
z up); for every arm robosuite models that is :data:`TABLE_FRAME`, ``p_ws = p_world + (0.56, 0,
0)``; the table top is at z = 0.80 m in both frames.

What is derived from the arm's model rather than configured (:class:`GripperGeometry`, measured
at construction with the fingers open and the gripper pointing down, and over a closing in the
air): how far the pads' lower edges reach beyond the grip site (where the grip site goes for a
grasp) and how far the fingertips do while closing down to an object's width (the lowest
grip-site height over the table for that object), the fingers' closing axis (turned to the world y
axis), their opening (the widest object feature they close on) and the arm's reach (its chain
of joint anchors from the shoulder; an object beyond it is a one-line error).

Control: one :meth:`RobosuiteArm.apply` is one control step of ``dt`` (``control_freq =
1/dt``, 50 physics substeps of 2 ms at the default 0.1 s). The arm keeps a *target* position;
``apply(d)`` moves the target by ``d`` (clipped to the reachable box and kept within ``max_lead``
of the achieved position so it cannot wind up when the arm is blocked), sends it to the OSC as an
absolute world-frame goal, steps the physics and returns the *achieved* grip-site position.
The gripper orientation is held fixed, pointing down with the fingers closing along the world
y axis. In ``"2d"`` mode the target height is pinned to the height of the last :meth:`reset`.

Grasping (:class:`~sapomdp.autonomy.grasp.GraspingArm`): :meth:`RobosuiteArm.grasp_steps`
runs :func:`~sapomdp.robot.osc_grasp.grasp_motion` — approach, descend, close the Rethink
gripper, lift — as control steps of the same OSC. The objects are free bodies; :meth:`reset`
reopens the gripper and puts them back where they started.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Generator, Iterator, Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sapomdp.autonomy.arm import Vec3
from sapomdp.autonomy.grasp import GraspOutcome, GraspStep, finished
from sapomdp.config import RobotName
from sapomdp.errors import UserError
from sapomdp.robot.frames import WorkspaceFrame
from sapomdp.robot.osc_grasp import GraspMotion, grasp_motion
from sapomdp.robot.robosuite_speed import (
    hold_fixed_base_origin,
    hold_gripper_output,
    lean_reference_update,
)
from sapomdp.robot.site_ik import site_posture

if TYPE_CHECKING:
    from sapomdp.config import SAConfig
    from sapomdp.config import SceneObject as ObjectSpec
    from sapomdp.robot.table_env import SapomdpTableEnv

#: Table footprint and top in the world frame (robosuite's Lift table), m.
_TABLE_HALF_X, _TABLE_HALF_Y, _TABLE_TOP_Z = 0.4, 0.4, 0.8
#: The workspace frame of the table scene for every arm robosuite models: origin on the floor
#: below the base, which robosuite's ``base_xpos_offset["table"]`` puts 0.16 m behind the
#: table's edge (:func:`table_frame` reads it from the arm's model).
TABLE_FRAME = WorkspaceFrame(origin_world=(-0.16 - _TABLE_HALF_X, 0.0, 0.0))
#: The gap kept between the fingertips and the table top while grasping, m.
_FINGERTIP_TABLE_GAP = 0.002
#: Fingers slower than this (m/s) have stopped closing.
_FINGERS_STOPPED_SPEED = 0.005
#: The open pads must clear an object's grasp width by this much in all, m.
_OPENING_MARGIN = 0.005
#: The slowest a gripper command may sweep its whole range, s: robosuite ramps it by the
#: gripper's ``speed`` per control step, tuned to its own control rate (the Rethink's 0.2 per
#: step is 1 s at 10 Hz; the JACO hand's 0.01 would be 20 s), so a slower gripper is sped up to
#: this (:meth:`RobosuiteArm._quicken_gripper`).
GRIPPER_SWEEP_S = 1.0
#: Control steps a reset may take to settle (the Kinova3 wanders up to 8 mm for 5 s near the
#: far side of the paper's table before it settles).
_SETTLE_STEPS = 150
#: Orientation error (rad) within which the gripper counts as pointing down, fingers along y.
_ALIGNED_RAD = math.radians(0.5)
#: The open fingers' footprints must keep this far from a neighbouring object's, m (the
#: descent's lateral tracking error is up to about 3 mm).
_NEIGHBOUR_CLEARANCE = 0.005
#: The turns about the vertical a grasp may give the fingers' closing axis, rad, in the order
#: tried (the smallest first): up to 45 deg either way, so that the closing axis stays nearer
#: the object's grasp axis (world y) than across it.
_GRASP_TURNS_RAD = tuple(
    math.radians(sign * deg) for deg in range(0, 50, 5) for sign in ((1,) if deg == 0 else (1, -1))
)
#: The most the fingers' closing axis turns about the vertical per control step, rad.
_TURN_STEP_RAD = math.radians(12.0)
#: robosuite's gripper classes (and their subclasses) whose fingers are hinged at the knuckles
#: with torque-limited joints (the JACO hands: 0.3 N m a finger): a contact near the fingertip
#: is squeezed least, so they take an object as deep as it allows (``deep_pad_point_obj``),
#: where their curled tips can carry it from below. The Rethink, Panda and Robotiq fingers
#: close parallel pads.
_HINGED_FINGER_GRIPPERS = frozenset({"JacoThreeFingerGripperBase"})


def table_frame(robot: RobotName | str) -> WorkspaceFrame:
    """The workspace frame of ``robot`` at the table: origin on the floor below its base (where
    its robosuite model puts the base for the table), axes along the world's."""
    from sapomdp.robot.table_env import table_base_world

    x, y, _ = table_base_world(str(robot))
    return WorkspaceFrame(origin_world=(x, y, 0.0))


@dataclass(frozen=True)
class GripperGeometry:
    """What the grasp needs to know about an arm's gripper, measured from its model with the
    fingers open and the gripper pointing down (m, along the pointing direction from the grip
    site unless said otherwise).

    Depths are of the geoms' actual shapes (a mesh's vertices, a primitive's bounding box):
    the box bounding a rotated mesh reaches up to 5 mm deeper than the JACO finger it holds.

    Attributes:
        tip_depth_m: how far the lowest finger geom reaches below the grip site, open or at any
            point of closing (hinged fingers curl down).
        pad_depth_m: how far the open finger pads' lower edges reach below the grip site (the
            shallower pad's).
        pad_length_m: the pads' extent along the pointing direction.
        opening_m: distance between the open pads' inner faces along the closing axis.
        reach_m: the length of the arm's chain of joint anchors from its shoulder (the second
            joint) to the grip site: no grip-site position farther from the shoulder is reachable.
        shoulder_world: the shoulder joint's anchor, world frame, m.
        closing: the closing in the air, one row open and one a control step until closed:
            the opening between the pads' inner faces and the depth of the lowest finger geom
            (m each). Hinged and linkage fingers (the JACO hand's, the Robotiq
            2F-140's) move down as they close, so how deep the fingertips reach before the
            pads meet an object depends on its width (:meth:`tip_depth_until`).
        finger_footprints: each open finger's footprint, the rectangle (x_min, x_max, y_min,
            y_max) bounding its geoms' lowest ``pad_length_m`` (the part that comes down
            beside the object), world axes relative to the grip site with the fingers closing
            along y, m.
        hinged: the fingers are hinged at torque-limited knuckles (the JACO hand's), so a grasp
            puts the pads at an object's ``deep_pad_point_obj`` instead of its
            ``pad_point_obj``.
    """

    tip_depth_m: float
    pad_depth_m: float
    pad_length_m: float
    opening_m: float
    reach_m: float
    shoulder_world: tuple[float, float, float]
    closing: tuple[tuple[float, float], ...] = ()
    finger_footprints: tuple[tuple[float, float, float, float], ...] = ()
    hinged: bool = False

    def tip_depth_until(self, width_m: float) -> float:
        """The deepest any finger geom reaches below the grip site while closing on an object
        ``width_m`` wide, until the pads meet it (m): the rows of :attr:`closing` while the
        pads are wider apart, and the first row at which they are not (:attr:`tip_depth_m`
        if the closing was not measured)."""
        if not self.closing:
            return self.tip_depth_m
        deepest = 0.0
        for opening, tip in self.closing:
            deepest = max(deepest, tip)
            if opening <= width_m:
                break
        return deepest


def _table_top_ws(x: float, y: float) -> tuple[float, float, float]:
    p = TABLE_FRAME.to_workspace((x, y, _TABLE_TOP_Z))
    return (round(float(p[0]), 6), round(float(p[1]), 6), round(float(p[2]), 6))


#: The table top in the workspace frame, ``(low, high)`` m: where objects can stand (x, y in
#: the box, z at or above ``low[2]``, the top itself).
TABLE_TOP_REGION_WS = (
    _table_top_ws(-_TABLE_HALF_X, -_TABLE_HALF_Y),
    _table_top_ws(_TABLE_HALF_X, _TABLE_HALF_Y),
)


class MotionSpace(StrEnum):
    """``2d``: the gripper stays at the reset height; ``3d``: it moves in x, y and z."""

    TWO_D = "2d"
    THREE_D = "3d"


class RenderUnavailable(RuntimeError):
    """Offscreen rendering could not start (no working OpenGL backend); the message says why."""


@dataclass(frozen=True)
class CameraView:
    """A free camera looking at the table (MuJoCo ``mjvCamera`` parameters).

    Attributes:
        lookat_world: point the camera looks at, world frame, m.
        distance: distance from the point, m.
        azimuth: deg, about the world z axis (180 = looking from +x back toward the robot).
        elevation: deg, negative = looking down.
    """

    lookat_world: tuple[float, float, float] = (-0.05, 0.0, 0.9)
    distance: float = 1.3
    azimuth: float = 145.0
    elevation: float = -30.0


class RobosuiteArm:
    """A robosuite arm as an :class:`~sapomdp.autonomy.arm.ArmBackend` and
    :class:`~sapomdp.autonomy.arm.RenderableArm`.

    Args:
        objects: object name → object centre in the workspace frame, m (must lie over the table).
        object_specs: object name → its config entry (model, file, scale, mass, grasp height);
            an object without one gets its model by name (``model = "auto"``).
        robot: which robosuite arm (with its default gripper).
        workspace_low: lower corner of the workspace box, workspace frame, m.
        workspace_high: upper corner of the workspace box, m.
        dt: control period, s (robosuite ``control_freq = 1/dt``).
        space: ``"2d"`` or ``"3d"`` (see :class:`MotionSpace`).
        frame: world ↔ workspace transform; the default is :func:`table_frame` of ``robot``.
        table_clearance: lowest grip-site height above the table top, m (keeps the fingers off
            the table).
        max_lead: largest distance the commanded target may run ahead of the achieved
            position, m.
        render_size: (width, height) of :meth:`render_frame` images, pixels.
        camera: the view :meth:`render_frame` uses.
        kp: OSC stiffness (robosuite's default is 150; 300 is the top of its range and halves
            the tracking lag).
        grasp: speeds and tolerances of :meth:`grasp_steps`.
        lean_controllers: remove robosuite's per-substep overhead that changes no torque
            (:mod:`sapomdp.robot.robosuite_speed`; the same trajectory bit for bit, 1.15-1.25x
            the physics + OSC rate per CPU second); ``False`` runs robosuite's controllers as
            they are (for benchmarks to compare).

    Raises:
        UserError: a bad argument, an object off the table, out of the arm's reach, wider than
            its open fingers, or whose model does not load.
    """

    def __init__(
        self,
        objects: Mapping[str, Sequence[float]],
        workspace_low: ArrayLike = (0.0, -1.0, 0.0),
        workspace_high: ArrayLike = (2.0, 1.0, 2.0),
        dt: float = 0.1,
        space: MotionSpace | str = MotionSpace.THREE_D,
        frame: WorkspaceFrame | None = None,
        object_specs: Mapping[str, ObjectSpec] | None = None,
        robot: RobotName | str = RobotName.SAWYER,
        table_clearance: float = 0.03,
        max_lead: float = 0.05,
        render_size: tuple[int, int] = (480, 360),
        camera: CameraView | None = None,
        kp: float = 300.0,
        grasp: GraspMotion | None = None,
        lean_controllers: bool = True,
    ) -> None:
        if not (math.isfinite(dt) and dt > 0):
            raise UserError(f"dt = {dt} must be a positive number of seconds")
        substeps = dt / 0.002
        if abs(substeps - round(substeps)) > 1e-6:
            raise UserError(f"dt = {dt} s must be a multiple of the 2 ms physics step")
        try:
            self.space = MotionSpace(space)
        except ValueError:
            raise UserError(f"space = {space!r} is not one of '2d', '3d'") from None
        try:
            self.robot = RobotName(robot)
        except ValueError:
            valid = ", ".join(repr(r.value) for r in RobotName)
            raise UserError(f"robot = {robot!r} is not one of {valid}") from None
        self.frame = frame if frame is not None else table_frame(self.robot)
        self.dt = float(dt)
        self.workspace_low = np.asarray(workspace_low, dtype=np.float64)
        self.workspace_high = np.asarray(workspace_high, dtype=np.float64)
        self.table_clearance = float(table_clearance)
        self.max_lead = float(max_lead)
        self.render_size = render_size
        self.camera = camera if camera is not None else CameraView()
        self.grasp_motion = grasp if grasp is not None else GraspMotion()
        self.lean_controllers = bool(lean_controllers)
        self.objects_ws: dict[str, Vec3] = {
            name: np.asarray(pos, dtype=np.float64) for name, pos in objects.items()
        }
        self.object_specs = dict(object_specs or {})
        self._check_objects_on_table()
        # Reachable box for the target: the workspace box, above the table.
        self._target_low = self.workspace_low.copy()
        self._table_top_ws = float(self.frame.to_workspace((0.0, 0.0, _TABLE_TOP_Z))[2])
        self._target_low[2] = max(self._target_low[2], self._table_top_ws + self.table_clearance)
        self._target_high = self.workspace_high.copy()

        self._env: SapomdpTableEnv = self._make_env(kp)
        self._renderer: Any = None
        self._closed = False
        self._target_ws = np.zeros(3)
        self._controller: Any = None
        self._goal_ori = np.eye(3)
        #: the fingers' closing axis turn about the vertical, held and aimed at, rad
        self._turn_rad = 0.0
        self._turn_goal_rad = 0.0
        self._reset_height_ws = 0.0
        self._base_rgba: dict[str, tuple[NDArray[np.float32], NDArray[np.float32]]] = {}
        self._gripper_closed = False
        self._grasp_outcome: GraspOutcome | None = None
        self._grasp_low = self._target_low.copy()
        #: every object's body position when the last reset had settled, workspace frame, m
        self._rest_ws: dict[str, Vec3] = {}
        try:
            self._setup_handles()
            self.gripper = self._measure_gripper()
            tip_low = self._table_top_ws + self.gripper.tip_depth_m + _FINGERTIP_TABLE_GAP
            self._grasp_low[2] = tip_low
            self._check_objects_graspable()
        except BaseException:
            self.close()
            raise

    @classmethod
    def from_config(cls, config: SAConfig, **kwargs: Any) -> RobosuiteArm:
        """The arm for a run configuration: its objects, workspace box, ``space`` and ``dt``;
        ``kwargs`` go to the constructor (render size, camera, gains)."""
        scene = config.scene
        return cls(
            objects={o.name: o.position for o in scene.objects},
            object_specs={o.name: o for o in scene.objects},
            robot=config.robot.name,
            workspace_low=scene.workspace_low,
            workspace_high=scene.workspace_high,
            dt=config.model.dt,
            space=str(scene.space),
            **kwargs,
        )

    # ------------------------------------------------------------------ construction

    def _check_objects_on_table(self) -> None:
        for name, p_ws in self.objects_ws.items():
            if p_ws.shape != (3,) or not np.isfinite(p_ws).all():
                raise UserError(f"object {name!r}: position must be 3 finite numbers in m")
            x, y, z = self.frame.to_world(p_ws)
            lo = self.frame.to_workspace((-_TABLE_HALF_X, -_TABLE_HALF_Y, _TABLE_TOP_Z))
            hi = self.frame.to_workspace((_TABLE_HALF_X, _TABLE_HALF_Y, _TABLE_TOP_Z))
            if abs(x) > _TABLE_HALF_X or abs(y) > _TABLE_HALF_Y or z < _TABLE_TOP_Z:
                raise UserError(
                    f"scene object {name!r} at {p_ws.round(3).tolist()} m is not on the robosuite "
                    f"table: x must be in [{lo[0]:.2f}, {hi[0]:.2f}], y in [{lo[1]:.2f}, "
                    f"{hi[1]:.2f}] and z >= {lo[2]:.2f} m (workspace frame)"
                )

    def _make_env(self, kp: float) -> SapomdpTableEnv:
        from sapomdp.robot.robosuite_runtime import import_robosuite

        suite = import_robosuite()
        from sapomdp.robot.table_env import SapomdpTableEnv

        robot = self.robot.value
        config = suite.load_composite_controller_config(controller="BASIC", robot=robot)
        right = dict(config["body_parts"]["right"])
        right.update(
            type="OSC_POSITION",
            input_type="absolute",  # we send the target position ourselves
            input_ref_frame="world",
            output_max=[0.05, 0.05, 0.05],
            output_min=[-0.05, -0.05, -0.05],
            kp=kp,
        )
        config["body_parts"] = {"right": right}
        positions_world: dict[str, tuple[float, float, float]] = {}
        for name, p in self.objects_ws.items():
            x, y, z = (float(v) for v in self.frame.to_world(p))
            positions_world[name] = (x, y, z)
        return SapomdpTableEnv(
            object_positions_world=positions_world,
            object_specs=self.object_specs,
            robots=robot,
            controller_configs=config,
            gripper_types="default",  # the arm's own: Rethink, Panda, Robotiq 85/140, JACO
            initialization_noise=None,
            use_camera_obs=False,
            has_renderer=False,
            has_offscreen_renderer=False,
            control_freq=round(1.0 / self.dt),
            lite_physics=True,
            horizon=10**9,
            ignore_done=True,
            hard_reset=False,
        )

    def _setup_handles(self) -> None:
        env = self._env
        model = env.sim.model
        self._gripper = env.robots[0].gripper["right"]
        self._gripper_dof = self._gripper.dof
        self._quicken_gripper()
        self._fix_action_dim()
        self._grip_site = model.site_name2id(self._gripper.important_sites["grip_site"])
        self._object_geoms: dict[str, list[int]] = {
            name: [model.geom_name2id(g) for g in obj.visual_geoms]
            for name, obj in env.scene_objects.items()
        }
        self._object_bodies = {
            name: model.body_name2id(obj.root_body) for name, obj in env.scene_objects.items()
        }
        self._object_contact_geoms = {
            name: {model.geom_name2id(g) for g in obj.contact_geoms}
            for name, obj in env.scene_objects.items()
        }
        self._finger_geoms = [
            {model.geom_name2id(g) for g in self._gripper.important_geoms[side]}
            for side in ("left_finger", "right_finger")
        ]
        self._table_geom = model.geom_name2id("table_collision")
        self._setup_fingers()

    def _quicken_gripper(self) -> None:
        """Make the gripper command sweep its range within :data:`GRIPPER_SWEEP_S`: a gripper
        whose robosuite ``speed`` (command change per control step) is slower gets a subclass
        with the speed that does (the JACO hand: 0.01 → 0.2 at 10 Hz)."""
        gripper = self._gripper
        fastest = 2.0 * self.dt / GRIPPER_SWEEP_S
        if float(gripper.speed) < fastest:
            base = type(gripper)
            gripper.__class__ = type(
                f"Quick{base.__name__}", (base,), {"speed": property(lambda _self: fastest)}
            )

    def _fix_action_dim(self) -> None:
        """Give the robot its action dimension once: robosuite derives it from the controllers'
        limits three times per physics substep (cProfile: 8 % of a control step), though the
        controllers, rebuilt on each reset from the same configuration, keep it."""
        robot = self._env.robots[0]
        dim = int(robot.action_dim)
        base = type(robot)
        robot.__class__ = type(
            f"Fixed{base.__name__}", (base,), {"action_dim": property(lambda _self: dim)}
        )

    def _lighten_controllers(self) -> None:
        """Remove robosuite's per-substep overhead that changes no torque
        (:mod:`sapomdp.robot.robosuite_speed`; the trajectory stays the same bit for bit). After
        each ``env.reset``: robosuite rebuilds its controllers there."""
        from robosuite.robots.fixed_base_robot import FixedBaseRobot

        if not self.lean_controllers:
            return
        robot = self._env.robots[0]
        lean_reference_update(self._controller)
        if isinstance(robot, FixedBaseRobot):
            hold_fixed_base_origin(robot.composite_controller)
        for part in robot.composite_controller.grippers:
            hold_gripper_output(robot.part_controllers[part])

    def _setup_fingers(self) -> None:
        """Finger joints and their open and closed positions: the ends of the range both the
        joint and its position actuator reach, the open end being the one robosuite's gripper
        command drives it to when opening (its ``format_action`` saturated at open)."""
        m = self.mj_model
        self._finger_qpos: list[int] = []
        self._finger_qvel: list[int] = []
        self._finger_open_closed: list[tuple[float, float]] = []
        opening = np.zeros(self._gripper_dof)
        for _ in range(math.ceil(2.0 / float(self._gripper.speed)) + 1):
            opening = np.asarray(self._gripper.format_action(-np.ones(self._gripper_dof)))
        self._gripper.current_action = np.zeros_like(self._gripper.current_action)
        for actuator, command in zip(self._gripper.actuators, opening, strict=True):
            a = self._env.sim.model.actuator_name2id(actuator)
            j = int(m.actuator_trnid[a, 0])
            lo = max(float(m.jnt_range[j, 0]), float(m.actuator_ctrlrange[a, 0]))
            hi = min(float(m.jnt_range[j, 1]), float(m.actuator_ctrlrange[a, 1]))
            self._finger_qpos.append(int(m.jnt_qposadr[j]))
            self._finger_qvel.append(int(m.jnt_dofadr[j]))
            self._finger_open_closed.append((lo, hi) if command < 0 else (hi, lo))
        names = self._gripper.important_geoms
        self._pad_geoms = [
            [self._env.sim.model.geom_name2id(g) for g in names[side]]
            for side in ("left_fingerpad", "right_fingerpad")
        ]

    def _site_frame(self) -> tuple[Vec3, NDArray[np.float64]]:
        """The grip site's position (world, m) and rotation (world from site, 3×3); its z axis
        is the gripper's pointing direction."""
        data = self.mj_data
        rot = np.asarray(data.site_xmat[self._grip_site], dtype=np.float64).reshape(3, 3)
        return np.array(data.site_xpos[self._grip_site], dtype=np.float64), rot

    def _geom_points_site(self, geoms: Sequence[int]) -> NDArray[np.float64]:
        """Points bounding the geoms' shapes in the grip-site frame, m (N×3): a mesh's vertices
        (MuJoCo stores them in the geom's frame), a primitive's bounding-box corners."""
        import mujoco

        model, data = self.mj_model, self.mj_data
        origin, rot = self._site_frame()
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        out = []
        for g in geoms:
            if int(model.geom_type[g]) == mujoco.mjtGeom.mjGEOM_MESH:
                mesh = int(model.geom_dataid[g])
                start = int(model.mesh_vertadr[mesh])
                local = np.asarray(model.mesh_vert[start : start + int(model.mesh_vertnum[mesh])])
            else:
                local = signs * model.geom_aabb[g, 3:] + model.geom_aabb[g, :3]
            geom_rot = np.asarray(data.geom_xmat[g]).reshape(3, 3)
            world = local @ geom_rot.T + data.geom_xpos[g]
            out.append((world - origin) @ rot)
        return np.concatenate(out)

    def _closing_axis_site(self) -> Vec3:
        """Unit vector (grip-site frame, perpendicular to its z axis) from the left finger pads
        toward the right ones."""
        left, right = (self._geom_points_site(g).mean(axis=0) for g in self._pad_geoms)
        axis = right - left
        axis[2] = 0.0
        return axis / float(np.linalg.norm(axis))

    def _down_orientation(self) -> NDArray[np.float64]:
        """The grip site's goal rotation (world from site): pointing straight down, fingers
        closing along the world y axis, the one of the two such rotations nearer the current."""
        _, rot = self._site_frame()
        c = self._closing_axis_site()
        z = np.array([0.0, 0.0, 1.0])
        side = 1.0 if float((rot @ c)[1]) >= 0.0 else -1.0
        site_basis = np.column_stack([c, z, np.cross(c, z)])
        world_basis = np.column_stack(
            [[0.0, side, 0.0], [0.0, 0.0, -1.0], np.cross([0.0, side, 0.0], [0.0, 0.0, -1.0])]
        )
        return np.asarray(world_basis @ site_basis.T, dtype=np.float64)

    def _orientation_error(self) -> float:
        """Angle between the grip site's rotation and the held goal rotation, rad."""
        _, rot = self._site_frame()
        cos = (float(np.trace(self._goal_ori.T @ rot)) - 1.0) / 2.0
        return math.acos(min(1.0, max(-1.0, cos)))

    def _measure_gripper(self) -> GripperGeometry:
        """Settle the arm where robosuite's reset posture puts the grip site, pointing down with
        the fingers open, and measure :class:`GripperGeometry` there (the fingertips' depth
        over a closing in the air too). Needs a :meth:`reset` before use."""
        self._env.reset()
        self._controller = self._env.robots[0].part_controllers["right"]
        self._settle(self.ee_position(), what="its reset posture")
        fingers = sorted(set().union(*self._finger_geoms))
        axis = self._closing_axis_site()

        def now() -> tuple[float, float]:
            pads = [self._geom_points_site(g) for g in self._pad_geoms]
            opening = float((pads[1] @ axis).min() - (pads[0] @ axis).max())
            return opening, float(self._geom_points_site(fingers)[:, 2].max())

        pads = [self._geom_points_site(g) for g in self._pad_geoms]
        pad_depth = float(min(p[:, 2].max() for p in pads))
        pad_length = pad_depth - float(max(p[:, 2].min() for p in pads))
        _, rot_site = self._site_frame()  # pointing down, closing along world y
        footprints = []
        for geoms in self._finger_geoms:
            local = self._geom_points_site(sorted(geoms))
            low = local[local[:, 2] >= float(local[:, 2].max()) - pad_length] @ rot_site.T
            footprints.append(
                (
                    float(low[:, 0].min()),
                    float(low[:, 0].max()),
                    float(low[:, 1].min()),
                    float(low[:, 1].max()),
                )
            )
        # Close in the air: hinged fingers (the JACO hand's) reach deepest on the way.
        closing = [now()]
        opening = closing[0][0]
        for _ in range(self.grasp_motion.max_close_steps):
            self.step_to(self._target_ws, close_gripper=True)
            closing.append(now())
            if self.gripper_settled():
                break
        tip_depth = max(row[1] for row in closing)
        data = self.mj_data
        joints = [int(j) for j in self._env.robots[0].joint_indexes]
        anchors = [np.asarray(data.xanchor[j], dtype=np.float64) for j in joints[1:]]
        anchors.append(self._site_frame()[0])
        reach = sum(float(np.linalg.norm(b - a)) for a, b in itertools.pairwise(anchors))
        x, y, z = (float(v) for v in anchors[0])
        return GripperGeometry(
            tip_depth_m=tip_depth,
            pad_depth_m=pad_depth,
            pad_length_m=pad_length,
            opening_m=opening,
            reach_m=reach,
            shoulder_world=(x, y, z),
            closing=tuple(closing),
            finger_footprints=tuple(footprints),
            hinged=any(c.__name__ in _HINGED_FINGER_GRIPPERS for c in type(self._gripper).__mro__),
        )

    def _check_objects_graspable(self) -> None:
        """Every object's grasp is within the arm's reach and its grasp width passes between
        the open pads."""
        geometry = self.gripper
        shoulder = np.asarray(geometry.shoulder_world)
        for name in self.objects_ws:
            obj = self._env.scene_objects[name]
            width = float(obj.grasp_width_m)
            if width > geometry.opening_m - _OPENING_MARGIN:
                raise UserError(
                    f"scene object {name!r} is {100 * width:.1f} cm wide where it is grasped "
                    f"(along y); the {self.robot.value}'s gripper opens "
                    f"{100 * geometry.opening_m:.1f} cm: scale it down"
                )
            grasp_world = self.frame.to_world(self.grasp_point_ws(name))
            distance = float(np.linalg.norm(grasp_world - shoulder))
            if distance > geometry.reach_m:
                p_ws = self.objects_ws[name].round(3).tolist()
                raise UserError(
                    f"scene object {name!r} at {p_ws} m is out of the {self.robot.value}'s reach: "
                    f"its grasp is {distance:.2f} m from the shoulder, the arm reaches "
                    f"{geometry.reach_m:.2f} m"
                )

    # ------------------------------------------------------------------ raw simulator access

    @property
    def mj_model(self) -> Any:
        """The ``mujoco.MjModel`` of the scene (for viewers)."""
        return self._env.sim.model._model

    @property
    def mj_data(self) -> Any:
        """The ``mujoco.MjData`` of the scene (for viewers)."""
        return self._env.sim.data._data

    def ee_position_world(self) -> Vec3:
        """The grip site in the world frame, m."""
        return np.array(self._env.sim.data.site_xpos[self._grip_site], dtype=np.float64)

    def gripper_z_axis_world(self) -> Vec3:
        """The grip site's z axis in the world frame (unit vector; (0, 0, -1) = pointing down)."""
        xmat = np.asarray(self._env.sim.data.site_xmat[self._grip_site]).reshape(3, 3)
        return np.array(xmat[:, 2], dtype=np.float64)

    @property
    def target_position(self) -> Vec3:
        """The OSC's current target, workspace frame, m."""
        return self._target_ws.copy()

    def hover_point(self, name: str, hover_height: float) -> Vec3:
        """The goal point ``hover_height`` (m) above object ``name``, workspace frame, m."""
        return self.objects_ws[name] + np.array([0.0, 0.0, hover_height])

    # ------------------------------------------------------------------ ArmBackend

    def _clip_target(self, target_ws: Vec3) -> Vec3:
        target = np.clip(target_ws, self._target_low, self._target_high)
        if self.space is MotionSpace.TWO_D:
            target[2] = self._reset_height_ws
        return target

    def _control_step(self) -> None:
        action = np.zeros(3 + self._gripper_dof)
        action[:3] = self.frame.to_world(self._target_ws)
        action[3:] = 1.0 if self._gripper_closed else -1.0
        if self._turn_rad != self._turn_goal_rad:
            step = self._turn_goal_rad - self._turn_rad
            self._turn_rad += max(-_TURN_STEP_RAD, min(_TURN_STEP_RAD, step))
            c, s = math.cos(self._turn_rad), math.sin(self._turn_rad)
            yaw = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            self._controller.goal_ori = yaw @ self._goal_ori
        # The OSC's nullspace term pulls the joints toward ``initial_joint`` (the reset posture);
        # with 7 joints and a 6-D task that pull leaks into the task space as a steady-state
        # error of several cm and a tilted gripper away from the reset pose. Re-anchoring it at
        # the current posture each control step leaves only nullspace damping (measured: settles
        # within 1 mm, gripper axis within 0.5° of vertical).
        self._controller.initial_joint = np.array(self._controller.joint_pos, dtype=np.float64)
        self._env.step(action)

    def reset(self, ee_start_ws: Vec3) -> Vec3:
        """Reset the simulation and put the grip site at ``ee_start_ws`` (m, workspace frame).

        The joints start in the IK posture for it (:meth:`_pose_at`; where IK finds none, from
        robosuite's reset posture the target moves at most 2 cm per control step), the gripper
        command fully open; then the arm settles (within 1 mm, or
        stopped within 2 mm: joint friction leaves up to about 1 mm of steady-state error in
        parts of the workspace; after 100 steps, nearly stopped within 2 mm) pointing down with
        the fingers open and closing along y; up to 150 steps.
        The objects are back at their start poses. Returns the achieved position.

        Raises:
            UserError: ``ee_start_ws`` is outside the reachable box or the arm cannot reach it.
        """
        start = np.asarray(ee_start_ws, dtype=np.float64)
        if start.shape != (3,) or not np.isfinite(start).all():
            raise UserError(f"ee_start must be 3 finite numbers in m, got {start.tolist()}")
        if (start < self._target_low - 1e-9).any() or (start > self._target_high + 1e-9).any():
            raise UserError(
                f"ee_start {start.tolist()} m is outside the {self.robot.value}'s box "
                f"{self._target_low.round(3).tolist()}..{self._target_high.round(3).tolist()} m "
                f"(workspace frame; at least {self.table_clearance} m above the table)"
            )
        self._env.reset()  # also puts the objects back at their start poses
        self._controller = self._env.robots[0].part_controllers["right"]
        self._pose_at(start)
        achieved = self._settle(start, what=f"ee_start {start.tolist()} m")
        self._rest_ws = self.object_positions_ws()
        return achieved

    def _pose_at(self, start: Vec3) -> None:
        """Put the arm's joints in a posture whose grip site is at ``start`` (m, workspace
        frame), pointing down with the fingers closing along y, found by IK from the reset
        posture (:func:`~sapomdp.robot.site_ik.site_posture`), so that :meth:`_settle` has only
        to hold it. Where IK finds none, the reset posture stays and :meth:`_settle` drives the
        arm (or says it cannot)."""
        import mujoco

        model, data = self.mj_model, self.mj_data
        joints = [int(j) for j in self._env.robots[0].joint_indexes]
        qpos_addresses = [int(model.jnt_qposadr[j]) for j in joints]
        posture = site_posture(
            model,
            data.qpos,
            model.site(self._grip_site).name,
            self.frame.to_world(start),
            self._down_orientation(),
            qpos_addresses,
        )
        if posture is None:
            return
        data.qpos[qpos_addresses] = posture
        data.qvel[[int(model.jnt_dofadr[j]) for j in joints]] = 0.0
        mujoco.mj_forward(model, data)
        self._controller.update(force=True)

    def _open_gripper_command(self) -> None:
        """Ramp robosuite's gripper command to fully open at once: ``env.reset`` leaves it
        halfway (0), so the open fingers would first half close and then open again for a
        second or more of the settling (the Sawyer's 21 reset steps were mostly that)."""
        gripper = self._gripper
        open_action = -np.ones(gripper.dof)
        for _ in range(1000):
            before = np.array(gripper.current_action, dtype=np.float64, copy=True)
            gripper.format_action(open_action)
            if np.array_equal(before, gripper.current_action):
                return

    def _settle(self, start: Vec3, what: str) -> Vec3:
        """After an ``env.reset``: point the gripper down with the fingers along y, open them
        and drive the grip site to ``start`` (m, workspace frame); returns where it got.

        Raises:
            UserError: it did not get there within :data:`_SETTLE_STEPS` control steps.
        """
        self._lighten_controllers()
        self._open_gripper_command()
        # robosuite rebuilds the controllers on reset: make the new one update goals from the
        # previous goal so the orientation set here is held.
        self._controller.set_goal_update_mode("desired")
        self._goal_ori = self._down_orientation()
        self._controller.goal_ori = self._goal_ori.copy()
        self._turn_rad = self._turn_goal_rad = 0.0
        self._gripper_closed = False
        self._grasp_outcome = None
        self._reset_height_ws = float(start[2])
        self._target_ws = self.ee_position()
        for k in range(_SETTLE_STEPS):
            error = start - self._target_ws
            dist = float(np.linalg.norm(error))
            self._target_ws = self._target_ws + (error if dist <= 0.02 else error * 0.02 / dist)
            self._control_step()
            achieved = self.ee_position()
            off, speed = float(np.linalg.norm(achieved - start)), self.ee_speed()
            settled = (off < 1e-3 and speed < 5e-3) or (off < 2e-3 and speed < 1e-4)
            # after 10 s, an arm still creeping within 2 mm (the Kinova3's nullspace) will do
            settled = settled or (k >= _SETTLE_STEPS * 2 // 3 and off < 2e-3 and speed < 1e-3)
            aligned = self._orientation_error() < _ALIGNED_RAD
            if dist == 0.0 and settled and aligned and self.gripper_closure() < 0.02:
                return achieved
        raise UserError(
            f"the {self.robot.value} could not reach {what} (got within "
            f"{np.linalg.norm(self.ee_position() - start):.3f} m, "
            f"{math.degrees(self._orientation_error()):.1f} deg); choose a point above the table"
        )

    def ee_speed(self) -> float:
        """Speed of the grip site, m/s."""
        return float(np.linalg.norm(self._controller.ref_pos_vel))

    def ee_position(self) -> Vec3:
        """The achieved grip-site position, workspace frame, m (read from the simulation)."""
        return self.frame.to_workspace(self.ee_position_world())

    def apply(self, displacement_ws: Vec3) -> Vec3:
        """Move the target by ``displacement_ws`` (m, workspace frame), run one control step of
        ``dt`` and return the achieved grip-site position (m, workspace frame)."""
        d = np.asarray(displacement_ws, dtype=np.float64)
        if d.shape != (3,) or not np.isfinite(d).all():
            raise ValueError(f"displacement must be 3 finite numbers in m, got {d.tolist()}")
        target = self._clip_target(self._target_ws + d)
        lead = target - self.ee_position()
        if self.space is MotionSpace.TWO_D:
            lead[2] = 0.0
        lead_len = float(np.linalg.norm(lead))
        if lead_len > self.max_lead:
            target = self._clip_target(target - lead * (1.0 - self.max_lead / lead_len))
        self._target_ws = target
        self._control_step()
        return self.ee_position()

    # ------------------------------------------------------------------ GraspingArm

    def grasp_steps(self, object_name: str) -> Iterator[GraspStep]:
        """Grasp ``object_name`` and lift it (:func:`~sapomdp.robot.osc_grasp.grasp_motion`
        with :attr:`grasp_motion`); each ``next()`` runs one control step. The gripper stays
        closed afterwards (until :meth:`reset`).

        Raises:
            KeyError: no object of that name.
        """
        if object_name not in self.objects_ws:
            raise KeyError(f"no object {object_name!r}; objects: {sorted(self.objects_ws)}")
        self._grasp_outcome = None
        self._grasp_low[2] = self.grasp_floor_ws(object_name)
        self._turn_goal_rad = self.grasp_turn_rad(object_name)
        return self._run_grasp(object_name)

    def _run_grasp(self, object_name: str) -> Generator[GraspStep, None, None]:
        self._grasp_outcome = yield from grasp_motion(self, object_name, self.grasp_motion)

    def grasp_outcome(self) -> GraspOutcome:
        """The outcome of the last grasp (once its steps are exhausted).

        Raises:
            RuntimeError: no grasp has finished since the last reset.
        """
        return finished(self._grasp_outcome)

    def step_to(self, target_ws: Vec3, *, close_gripper: bool) -> Vec3:
        """One control step toward an absolute OSC target (m, workspace frame) with the gripper
        commanded closed or open; returns the achieved grip-site position. For motion
        primitives: the target is clipped to the workspace box and kept only so high above the
        table that the fingertips clear it (not :attr:`table_clearance`), and ``"2d"`` mode does
        not pin its height. robosuite moves the Rethink gripper's command 20 % of its range per
        control step, so it takes 10 steps to close fully."""
        self._target_ws = np.clip(
            np.asarray(target_ws, dtype=np.float64), self._grasp_low, self._target_high
        )
        self._gripper_closed = close_gripper
        self._control_step()
        return self.ee_position()

    def object_position_world(self, name: str) -> Vec3:
        """The current position of object ``name``'s MuJoCo body, world frame, m."""
        return np.array(self.mj_data.xpos[self._object_bodies[name]], dtype=np.float64)

    def object_positions_ws(self) -> dict[str, Vec3]:
        """Every object's current body position (its live MuJoCo pose, not the configured
        one), workspace frame, m."""
        return {
            name: self.frame.to_workspace(self.object_position_world(name))
            for name in self.objects_ws
        }

    def scene_objects_ws(self) -> dict[str, Vec3] | None:
        """Each object's configured position moved by its body's displacement since the last
        :meth:`reset` settled, workspace frame, m (:class:`~sapomdp.autonomy.arm.ObjectSensingArm`:
        the goal points follow it). Measured from the settled pose, not from the configured
        one, so that a body settling into its resting contact (the lemon rolls a few mm) is
        no motion; ``None`` before the first reset."""
        if not self._rest_ws:
            return None
        live = self.object_positions_ws()
        return {name: self.objects_ws[name] + (live[name] - self._rest_ws[name]) for name in live}

    def object_up_axis_world(self, name: str) -> Vec3:
        """Object ``name``'s body z axis in the world frame (unit vector; (0, 0, 1) = upright)."""
        xmat = np.asarray(self.mj_data.xmat[self._object_bodies[name]]).reshape(3, 3)
        return np.array(xmat[:, 2], dtype=np.float64)

    def grasp_point_ws(self, name: str) -> Vec3:
        """Where the grip site goes to grasp object ``name``: its ``pad_point_obj`` (its
        ``deep_pad_point_obj`` for :attr:`GripperGeometry.hinged` fingers) on the
        body's current position and heading (yaw), raised by the depth of the gripper's pads
        where they meet the object's grasp width (the pads' lower edges then are at the pad
        point), but no lower than :meth:`grasp_floor_ws` (the fingertips clear the table);
        workspace frame, m."""
        body = self._object_bodies[name]
        xmat = np.asarray(self.mj_data.xmat[body]).reshape(3, 3)
        yaw = math.atan2(float(xmat[1, 0]), float(xmat[0, 0]))
        obj = self._env.scene_objects[name]
        gx, gy, gz = obj.deep_pad_point_obj if self.gripper.hinged else obj.pad_point_obj
        c, s = math.cos(yaw), math.sin(yaw)
        offset = np.array([c * gx - s * gy, s * gx + c * gy, gz + self.gripper.pad_depth_m])
        point = self.frame.to_workspace(self.object_position_world(name) + offset)
        point[2] = max(float(point[2]), self.grasp_floor_ws(name))
        return point

    def grasp_turn_rad(self, name: str) -> float:
        """The turn about the vertical (rad, counter-clockwise seen from above) the fingers'
        closing axis takes for a grasp of object ``name``, at most :data:`_TURN_STEP_RAD` a
        control step from the grasp's start (done before the descent's last 4 cm): the smallest
        of :data:`_GRASP_TURNS_RAD` that keeps the open fingers' footprints
        :data:`_NEIGHBOUR_CLEARANCE` from every other object's footprint (a circle of its
        ``footprint_radius_m`` about its live position), else the one that keeps them
        farthest. 0 whenever no neighbour is that near the open fingers.

        The Rethink fingers are 1.5 cm thick: grasped across y, the clutter lemon's near
        finger came down inside the compact bowl 3.8 cm away and, closing, pressed its rim
        against the lemon, which then came up with the bowl.
        """
        grasp = self.frame.to_world(self.grasp_point_ws(name))[:2]
        neighbours = [
            (
                self.object_position_world(other)[:2] - grasp,
                float(self._env.scene_objects[other].footprint_radius_m),
            )
            for other in self.objects_ws
            if other != name
        ]
        best_turn, best_gap = 0.0, -math.inf
        for turn in _GRASP_TURNS_RAD:
            c, s = math.cos(turn), math.sin(turn)
            gap = math.inf
            for offset, radius in neighbours:
                # the neighbour's centre in the turned fingers' axes
                qx = c * float(offset[0]) + s * float(offset[1])
                qy = -s * float(offset[0]) + c * float(offset[1])
                for x_min, x_max, y_min, y_max in self.gripper.finger_footprints:
                    dx = max(x_min - qx, 0.0, qx - x_max)
                    dy = max(y_min - qy, 0.0, qy - y_max)
                    gap = min(gap, math.hypot(dx, dy) - radius)
            if gap >= _NEIGHBOUR_CLEARANCE:
                return turn
            if gap > best_gap:
                best_turn, best_gap = turn, gap
        return best_turn

    def grasp_floor_ws(self, name: str) -> float:
        """The lowest grip-site height (workspace z, m) while grasping object ``name``: the
        fingertips stay :data:`_FINGERTIP_TABLE_GAP` over the table as deep as they reach
        while closing until the pads meet the object's grasp width."""
        width = float(self._env.scene_objects[name].grasp_width_m)
        return self._table_top_ws + self.gripper.tip_depth_until(width) + _FINGERTIP_TABLE_GAP

    def gripper_closure(self) -> float:
        """How far the fingers have closed, mean over both: 0 = fully open .. 1 = fully closed
        (at the joint limits)."""
        qpos = self.mj_data.qpos
        closures = [
            (open_q - float(qpos[i])) / (open_q - closed_q)
            for i, (open_q, closed_q) in zip(
                self._finger_qpos, self._finger_open_closed, strict=True
            )
        ]
        return float(np.clip(np.mean(closures), 0.0, 1.0))

    def gripper_settled(self) -> bool:
        """Whether the gripper command has reached its end (open or closed) and the fingers have
        stopped moving."""
        command_done = bool(np.all(np.abs(np.asarray(self._gripper.current_action)) >= 1.0))
        speeds = np.abs(self.mj_data.qvel[self._finger_qvel])
        return command_done and float(speeds.max()) < _FINGERS_STOPPED_SPEED

    def holds(self, name: str) -> bool:
        """Whether object ``name`` is in the gripper: in contact with both fingers and not with
        the table."""
        data = self.mj_data
        pairs = {
            (int(g1), int(g2))
            for g1, g2 in zip(
                data.contact.geom1[: data.ncon], data.contact.geom2[: data.ncon], strict=True
            )
        }
        obj = self._object_contact_geoms[name]

        def touches(others: set[int]) -> bool:
            return any((a in obj and b in others) or (b in obj and a in others) for a, b in pairs)

        return all(touches(f) for f in self._finger_geoms) and not touches({self._table_geom})

    def close(self) -> None:
        """Free the renderer and the simulation. Idempotent."""
        if self._closed:
            return
        self._closed = True
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self._env.close()

    # ------------------------------------------------------------------ RenderableArm

    def set_tints(self, tints: Mapping[str, tuple[float, float, float, float]]) -> None:
        """Colour each named object's visual geoms (and textured material) with an RGBA tint.

        Objects not named keep their current colour; :meth:`clear_tints` restores the originals.
        """
        model = self.mj_model
        for name, rgba in tints.items():
            if name not in self._object_geoms:
                raise KeyError(f"no object {name!r}; objects: {sorted(self._object_geoms)}")
            colour = np.asarray(rgba, dtype=np.float32)
            for g in self._object_geoms[name]:
                key = f"{name}/{g}"
                mat = int(model.geom_matid[g])
                if key not in self._base_rgba:
                    mat_rgba = model.mat_rgba[mat].copy() if mat >= 0 else np.zeros(4, np.float32)
                    self._base_rgba[key] = (model.geom_rgba[g].copy(), mat_rgba)
                model.geom_rgba[g] = colour
                if mat >= 0:
                    model.mat_rgba[mat] = colour

    def clear_tints(self) -> None:
        """Restore every tinted object's original colours."""
        model = self.mj_model
        for key, (geom_rgba, mat_rgba) in self._base_rgba.items():
            g = int(key.rsplit("/", 1)[1])
            model.geom_rgba[g] = geom_rgba
            mat = int(model.geom_matid[g])
            if mat >= 0:
                model.mat_rgba[mat] = mat_rgba
        self._base_rgba.clear()

    def _ensure_renderer(self) -> Any:
        if self._renderer is not None:
            return self._renderer
        import mujoco

        width, height = self.render_size
        model = self.mj_model
        model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
        model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width)
        except Exception as exc:  # GL context creation raises backend-specific errors
            raise RenderUnavailable(
                f"offscreen rendering failed ({type(exc).__name__}: {exc}); "
                "set MUJOCO_GL=osmesa or egl"
            ) from exc
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = self.camera.lookat_world
        cam.distance = self.camera.distance
        cam.azimuth = self.camera.azimuth
        cam.elevation = self.camera.elevation
        self._camera = cam
        # robosuite puts collision geoms in group 0 and visual geoms in group 1: draw only the
        # visual ones (drawing both z-fights and doubles the work).
        self._scene_option = mujoco.MjvOption()
        self._scene_option.geomgroup[0] = 0
        self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        return self._renderer

    def render_frame(
        self, tints: dict[str, tuple[float, float, float, float]], lines: list[str]
    ) -> NDArray[np.uint8]:
        """An RGB image (H×W×3, uint8) of the scene with objects tinted and ``lines`` drawn
        top-left.

        Raises:
            RenderUnavailable: no OpenGL context could be created.
        """
        from sapomdp.robot.video import draw_text_lines

        renderer = self._ensure_renderer()
        self.set_tints(tints)
        renderer.update_scene(self.mj_data, camera=self._camera, scene_option=self._scene_option)
        frame = np.asarray(renderer.render(), dtype=np.uint8)
        return draw_text_lines(frame, lines)
