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
The gripper orientation is held fixed, pointing down. In ``"2d"`` mode the target height is
pinned to the height of the last :meth:`reset`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sapomdp.autonomy.arm import Vec3
from sapomdp.errors import UserError
from sapomdp.robot.frames import WorkspaceFrame

if TYPE_CHECKING:
    from sapomdp.autonomy.config import SAConfig
    from sapomdp.robot.sawyer_env import SapomdpTableEnv

#: The workspace frame of the Sawyer table scene: origin on the floor below the robot base.
SAWYER_TABLE_FRAME = WorkspaceFrame(origin_world=(-0.56, 0.0, 0.0))

#: Table footprint and top in the world frame (robosuite's Lift table), m.
_TABLE_HALF_X, _TABLE_HALF_Y, _TABLE_TOP_Z = 0.4, 0.4, 0.8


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
        self.objects_ws: dict[str, Vec3] = {
            name: np.asarray(pos, dtype=np.float64) for name, pos in objects.items()
        }
        self._check_objects_on_table()
        # Reachable box for the target: the workspace box, above the table.
        self._target_low = self.workspace_low.copy()
        table_top_ws = self.frame.to_workspace((0.0, 0.0, _TABLE_TOP_Z))[2]
        self._target_low[2] = max(self._target_low[2], table_top_ws + self.table_clearance)
        self._target_high = self.workspace_high.copy()

        self._env: SapomdpTableEnv = self._make_env(kp)
        self._renderer: Any = None
        self._closed = False
        self._target_ws = np.zeros(3)
        self._controller: Any = None
        self._reset_height_ws = 0.0
        self._base_rgba: dict[str, tuple[NDArray[np.float32], NDArray[np.float32]]] = {}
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
        robot = env.robots[0]
        self._gripper_dof = robot.gripper["right"].dof
        site_name = robot.gripper["right"].important_sites["grip_site"]
        self._grip_site = env.sim.model.site_name2id(site_name)
        self._object_geoms: dict[str, list[int]] = {
            name: [env.sim.model.geom_name2id(g) for g in obj.visual_geoms]
            for name, obj in env.scene_objects.items()
        }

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
        action[3:] = -1.0  # gripper open
        # The OSC's nullspace term pulls the joints toward ``initial_joint`` (the reset posture);
        # with 7 joints and a 6-D task that pull leaks into the task space as a steady-state
        # error of several cm and a tilted gripper away from the reset pose. Re-anchoring it at
        # the current posture each control step leaves only nullspace damping (measured: settles
        # within 1 mm, gripper axis within 0.5° of vertical).
        self._controller.initial_joint = np.array(self._controller.joint_pos, dtype=np.float64)
        self._env.step(action)

    def reset(self, ee_start_ws: Vec3) -> Vec3:
        """Reset the simulation and drive the grip site to ``ee_start_ws`` (m, workspace frame).

        The target moves at most 2 cm per control step, then the arm settles; up to 100 steps.
        Returns the achieved position.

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
        self._env.reset()
        # robosuite rebuilds the controllers on reset: fetch the new one, and make it update goals
        # from the previous goal so the initial (downward) orientation is held.
        self._controller = self._env.robots[0].part_controllers["right"]
        self._controller.set_goal_update_mode("desired")
        self._reset_height_ws = float(start[2])
        self._target_ws = self.ee_position()
        for _ in range(100):
            error = start - self._target_ws
            dist = float(np.linalg.norm(error))
            self._target_ws = self._target_ws + (error if dist <= 0.02 else error * 0.02 / dist)
            self._control_step()
            achieved = self.ee_position()
            speed = float(np.linalg.norm(self._controller.ref_pos_vel))
            if dist == 0.0 and np.linalg.norm(achieved - start) < 1e-3 and speed < 5e-3:
                return achieved
        raise UserError(
            f"the Sawyer could not reach ee_start {start.tolist()} m (got within "
            f"{np.linalg.norm(self.ee_position() - start):.3f} m); choose a point above the table"
        )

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
