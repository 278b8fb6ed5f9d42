"""A simulated Sawyer behind the :class:`~sapomdp.autonomy.arm.ArmBackend` protocol (robosuite).

robosuite provides the Sawyer model and meshes, the Rethink gripper and the operational-space
controller (OSC, position only, inside robosuite's ``BASIC`` composite controller). The scene —
table, robosuite's lemon, and a bowl and a spoon built from primitives — is
:class:`~sapomdp.robot.sawyer_env.SapomdpTableEnv`.

Frames: the arm's public API is in the SAPOMDP workspace frame (m). :data:`SAWYER_TABLE_FRAME`
puts the workspace origin on the floor directly below the Sawyer base, axes aligned with
robosuite's world (x away from the robot over the table, y left, z up), so
``p_ws = p_world + (0.56, 0, 0)``; the table top is at z = 0.80 m in both frames.

Control: one :meth:`RobosuiteSawyerArm.apply` is one control step of ``dt`` (``control_freq =
1/dt``, 50 physics substeps of 2 ms at the default 0.1 s). The arm keeps a *target* position;
``apply(d)`` moves the target by ``d`` (clipped to the reachable box and kept within ``max_lead``
of the achieved position so it cannot wind up when the arm is blocked), sends it to the OSC as an
absolute world-frame goal, steps the physics and returns the *achieved* grip-site position.
The gripper orientation is held fixed, pointing down with the fingers closing along the world
y axis. In ``"2d"`` mode the target height is pinned to the height of the last :meth:`reset`.

Grasping (:class:`~sapomdp.autonomy.grasp.GraspingArm`): :meth:`RobosuiteSawyerArm.grasp_steps`
runs :func:`~sapomdp.robot.sawyer_grasp.grasp_motion` — approach, descend, close the Rethink
gripper, lift — as control steps of the same OSC. The objects are free bodies; :meth:`reset`
reopens the gripper and puts them back where they started.
"""

from __future__ import annotations

import math
from collections.abc import Generator, Iterator, Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sapomdp.autonomy.arm import Vec3
from sapomdp.autonomy.grasp import GraspOutcome, GraspStep, finished
from sapomdp.errors import UserError
from sapomdp.robot.frames import WorkspaceFrame
from sapomdp.robot.sawyer_grasp import GraspMotion, grasp_motion

if TYPE_CHECKING:
    from sapomdp.config import SAConfig
    from sapomdp.robot.sawyer_env import SapomdpTableEnv

#: The workspace frame of the Sawyer table scene: origin on the floor below the robot base.
SAWYER_TABLE_FRAME = WorkspaceFrame(origin_world=(-0.56, 0.0, 0.0))

#: Table footprint and top in the world frame (robosuite's Lift table), m.
_TABLE_HALF_X, _TABLE_HALF_Y, _TABLE_TOP_Z = 0.4, 0.4, 0.8
#: How far the Rethink fingertips reach below the grip site, m (``rethink_gripper.xml``), and
#: the gap kept between them and the table top while grasping, m.
_FINGERTIP_BELOW_GRIP_SITE, _FINGERTIP_TABLE_GAP = 0.014, 0.002
#: Fingers slower than this (m/s) have stopped closing.
_FINGERS_STOPPED_SPEED = 0.005


def _table_top_ws(x: float, y: float) -> tuple[float, float, float]:
    p = SAWYER_TABLE_FRAME.to_workspace((x, y, _TABLE_TOP_Z))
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


class RobosuiteSawyerArm:
    """robosuite's Sawyer as an :class:`~sapomdp.autonomy.arm.ArmBackend` and
    :class:`~sapomdp.autonomy.arm.RenderableArm`.

    Args:
        objects: object name → object centre in the workspace frame, m (must lie over the table).
        workspace_low: lower corner of the workspace box, workspace frame, m.
        workspace_high: upper corner of the workspace box, m.
        dt: control period, s (robosuite ``control_freq = 1/dt``).
        space: ``"2d"`` or ``"3d"`` (see :class:`MotionSpace`).
        frame: world ↔ workspace transform; the default matches the table scene.
        table_clearance: lowest grip-site height above the table top, m (keeps the fingers off
            the table).
        max_lead: largest distance the commanded target may run ahead of the achieved
            position, m.
        render_size: (width, height) of :meth:`render_frame` images, pixels.
        camera: the view :meth:`render_frame` uses.
        kp: OSC stiffness (robosuite's default is 150; 300 is the top of its range and halves
            the tracking lag).
        grasp: speeds and tolerances of :meth:`grasp_steps`.
    """

    def __init__(
        self,
        objects: Mapping[str, Sequence[float]],
        workspace_low: ArrayLike = (0.0, -1.0, 0.0),
        workspace_high: ArrayLike = (2.0, 1.0, 2.0),
        dt: float = 0.1,
        space: MotionSpace | str = MotionSpace.THREE_D,
        frame: WorkspaceFrame = SAWYER_TABLE_FRAME,
        table_clearance: float = 0.03,
        max_lead: float = 0.05,
        render_size: tuple[int, int] = (480, 360),
        camera: CameraView | None = None,
        kp: float = 300.0,
        grasp: GraspMotion | None = None,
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
        self.frame = frame
        self.dt = float(dt)
        self.workspace_low = np.asarray(workspace_low, dtype=np.float64)
        self.workspace_high = np.asarray(workspace_high, dtype=np.float64)
        self.table_clearance = float(table_clearance)
        self.max_lead = float(max_lead)
        self.render_size = render_size
        self.camera = camera if camera is not None else CameraView()
        self.grasp_motion = grasp if grasp is not None else GraspMotion()
        self.objects_ws: dict[str, Vec3] = {
            name: np.asarray(pos, dtype=np.float64) for name, pos in objects.items()
        }
        self._check_objects_on_table()
        # Reachable box for the target: the workspace box, above the table.
        self._target_low = self.workspace_low.copy()
        table_top_ws = self.frame.to_workspace((0.0, 0.0, _TABLE_TOP_Z))[2]
        self._target_low[2] = max(self._target_low[2], table_top_ws + self.table_clearance)
        self._target_high = self.workspace_high.copy()
        self._grasp_low = self._target_low.copy()
        self._grasp_low[2] = table_top_ws + _FINGERTIP_BELOW_GRIP_SITE + _FINGERTIP_TABLE_GAP

        self._env: SapomdpTableEnv = self._make_env(kp)
        self._renderer: Any = None
        self._closed = False
        self._target_ws = np.zeros(3)
        self._controller: Any = None
        self._reset_height_ws = 0.0
        self._base_rgba: dict[str, tuple[NDArray[np.float32], NDArray[np.float32]]] = {}
        self._gripper_closed = False
        self._grasp_outcome: GraspOutcome | None = None
        self._setup_handles()

    @classmethod
    def from_config(cls, config: SAConfig, **kwargs: Any) -> RobosuiteSawyerArm:
        """The arm for a run configuration: its objects, workspace box, ``space`` and ``dt``;
        ``kwargs`` go to the constructor (render size, camera, gains)."""
        scene = config.scene
        return cls(
            objects={o.name: o.position for o in scene.objects},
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
        from sapomdp.robot.sawyer_env import SapomdpTableEnv

        config = suite.load_composite_controller_config(controller="BASIC", robot="Sawyer")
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
            robots="Sawyer",
            controller_configs=config,
            gripper_types="default",  # the Rethink gripper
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

    def _setup_fingers(self) -> None:
        """Finger joints and their open and closed positions: the ends of the range both the
        joint and its position actuator reach, the open end being the one away from the other
        finger (the finger body's offset in the gripper base)."""
        m = self.mj_model
        self._finger_qpos: list[int] = []
        self._finger_qvel: list[int] = []
        self._finger_open_closed: list[tuple[float, float]] = []
        self._finger_joints: list[int] = []
        for actuator in self._gripper.actuators:
            a = self._env.sim.model.actuator_name2id(actuator)
            j = int(m.actuator_trnid[a, 0])
            lo = max(float(m.jnt_range[j, 0]), float(m.actuator_ctrlrange[a, 0]))
            hi = min(float(m.jnt_range[j, 1]), float(m.actuator_ctrlrange[a, 1]))
            outward = float(np.dot(m.jnt_axis[j], m.body_pos[m.jnt_bodyid[j]])) > 0.0
            self._finger_joints.append(j)
            self._finger_qpos.append(int(m.jnt_qposadr[j]))
            self._finger_qvel.append(int(m.jnt_dofadr[j]))
            self._finger_open_closed.append((hi, lo) if outward else (lo, hi))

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
        # The OSC's nullspace term pulls the joints toward ``initial_joint`` (the reset posture);
        # with 7 joints and a 6-D task that pull leaks into the task space as a steady-state
        # error of several cm and a tilted gripper away from the reset pose. Re-anchoring it at
        # the current posture each control step leaves only nullspace damping (measured: settles
        # within 1 mm, gripper axis within 0.5° of vertical).
        self._controller.initial_joint = np.array(self._controller.joint_pos, dtype=np.float64)
        self._env.step(action)

    def reset(self, ee_start_ws: Vec3) -> Vec3:
        """Reset the simulation and drive the grip site to ``ee_start_ws`` (m, workspace frame).

        The target moves at most 2 cm per control step, then the arm settles (within 1 mm, or
        stopped within 2 mm: joint friction leaves up to about 1 mm of steady-state error in
        parts of the workspace) with the fingers open and closing along y; up to 100 steps.
        The objects are back at their start poses. Returns the achieved position.

        Raises:
            UserError: ``ee_start_ws`` is outside the reachable box or the arm cannot reach it.
        """
        start = np.asarray(ee_start_ws, dtype=np.float64)
        if start.shape != (3,) or not np.isfinite(start).all():
            raise UserError(f"ee_start must be 3 finite numbers in m, got {start.tolist()}")
        if (start < self._target_low - 1e-9).any() or (start > self._target_high + 1e-9).any():
            raise UserError(
                f"ee_start {start.tolist()} m is outside the Sawyer's box "
                f"{self._target_low.round(3).tolist()}..{self._target_high.round(3).tolist()} m "
                f"(workspace frame; at least {self.table_clearance} m above the table)"
            )
        self._env.reset()  # also puts the objects back at their start poses
        # robosuite rebuilds the controllers on reset: fetch the new one, and make it update goals
        # from the previous goal so the initial (downward) orientation is held.
        self._controller = self._env.robots[0].part_controllers["right"]
        self._controller.set_goal_update_mode("desired")
        self._align_fingers_with_y()
        self._gripper_closed = False
        self._grasp_outcome = None
        self._reset_height_ws = float(start[2])
        self._target_ws = self.ee_position()
        for _ in range(100):
            error = start - self._target_ws
            dist = float(np.linalg.norm(error))
            self._target_ws = self._target_ws + (error if dist <= 0.02 else error * 0.02 / dist)
            self._control_step()
            achieved = self.ee_position()
            off, speed = float(np.linalg.norm(achieved - start)), self.ee_speed()
            settled = (off < 1e-3 and speed < 5e-3) or (off < 2e-3 and speed < 1e-4)
            aligned = abs(self._finger_yaw_error()) < math.radians(0.5)
            if dist == 0.0 and settled and aligned and self.gripper_closure() < 0.02:
                return achieved
        raise UserError(
            f"the Sawyer could not reach ee_start {start.tolist()} m (got within "
            f"{np.linalg.norm(self.ee_position() - start):.3f} m); choose a point above the table"
        )

    def _finger_yaw_error(self) -> float:
        """Angle about the vertical from the fingers' closing axis to the world y axis, rad
        (in [-π/2, π/2))."""
        axis = np.asarray(self.mj_data.xaxis[self._finger_joints[0]])
        yaw = math.atan2(float(axis[1]), float(axis[0]))
        return (math.pi - yaw) % math.pi - math.pi / 2.0

    def _align_fingers_with_y(self) -> None:
        """Turn the OSC's held orientation about the vertical so the fingers close along the
        world y axis (robosuite's reset posture has them about 10° off); the grip axis stays
        pointing down."""
        turn = self._finger_yaw_error()
        c, s = math.cos(turn), math.sin(turn)
        rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        self._controller.goal_ori = rz @ np.asarray(self._controller.goal_ori)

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
        """Grasp ``object_name`` and lift it (:func:`~sapomdp.robot.sawyer_grasp.grasp_motion`
        with :attr:`grasp_motion`); each ``next()`` runs one control step. The gripper stays
        closed afterwards (until :meth:`reset`).

        Raises:
            KeyError: no object of that name.
        """
        if object_name not in self.objects_ws:
            raise KeyError(f"no object {object_name!r}; objects: {sorted(self.objects_ws)}")
        self._grasp_outcome = None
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

    def object_up_axis_world(self, name: str) -> Vec3:
        """Object ``name``'s body z axis in the world frame (unit vector; (0, 0, 1) = upright)."""
        xmat = np.asarray(self.mj_data.xmat[self._object_bodies[name]]).reshape(3, 3)
        return np.array(xmat[:, 2], dtype=np.float64)

    def grasp_point_ws(self, name: str) -> Vec3:
        """Where the grip site goes to grasp object ``name``: its ``grasp_point_obj`` on the
        body's current position and heading (yaw), workspace frame, m."""
        body = self._object_bodies[name]
        xmat = np.asarray(self.mj_data.xmat[body]).reshape(3, 3)
        yaw = math.atan2(float(xmat[1, 0]), float(xmat[0, 0]))
        gx, gy, gz = self._env.scene_objects[name].grasp_point_obj
        c, s = math.cos(yaw), math.sin(yaw)
        offset = np.array([c * gx - s * gy, s * gx + c * gy, gz])
        return self.frame.to_workspace(self.object_position_world(name) + offset)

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
