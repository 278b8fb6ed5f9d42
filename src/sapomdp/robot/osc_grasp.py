"""The Sawyer's grasp primitive: approach, descend, close, lift, as 10 Hz OSC control steps.

:func:`grasp_motion` drives a :class:`~sapomdp.robot.robosuite_arm.RobosuiteArm` through the
phases of :class:`~sapomdp.autonomy.grasp.GraspPhase` by moving the OSC target a bounded distance
per control step, exactly as teleoperation does: no teleporting and no constraints, so whether
the object comes up is decided by the contact physics alone. The grasp point is read from the
object's current pose in MuJoCo (perfect perception) and the object's ``grasp_point_obj``. All
positions are in the workspace frame, m.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from sapomdp.autonomy.arm import Vec3
from sapomdp.autonomy.grasp import GraspOutcome, GraspPhase, GraspStep


class GraspingArm(Protocol):
    """What the grasp primitive drives (a :class:`~sapomdp.robot.robosuite_arm.RobosuiteArm`);
    positions in m, the workspace frame unless named ``_world``."""

    @property
    def target_position(self) -> Vec3: ...

    def step_to(self, target_ws: Vec3, *, close_gripper: bool) -> Vec3: ...

    def gripper_closure(self) -> float: ...

    def gripper_settled(self) -> bool: ...

    def object_position_world(self, name: str) -> Vec3: ...

    def grasp_point_ws(self, name: str) -> Vec3: ...

    def ee_position(self) -> Vec3: ...

    def ee_speed(self) -> float: ...

    def holds(self, name: str) -> bool: ...


@dataclass(frozen=True)
class GraspMotion:
    """Speeds and tolerances of the grasp primitive.

    Attributes:
        clearance_m: height of the approach above the grasp point, m.
        approach_step_m: largest target move per control step while approaching, m.
        descend_step_m: largest target move per control step while descending, m.
        lift_m: how far the gripper rises after closing, m.
        lift_step_m: largest target move per control step while lifting, m.
        tolerance_m: a move ends when the grip site is this close to its waypoint, m ...
        settled_speed: ... and moves slower than this, m/s.
        max_move_steps: a move also ends after this many control steps.
        max_close_steps: closing ends after this many control steps even if the fingers move.
    """

    clearance_m: float = 0.04
    approach_step_m: float = 0.02
    descend_step_m: float = 0.01
    lift_m: float = 0.10
    lift_step_m: float = 0.01
    tolerance_m: float = 0.003
    settled_speed: float = 0.01
    max_move_steps: int = 30
    max_close_steps: int = 25


def grasp_motion(
    arm: GraspingArm, object_name: str, motion: GraspMotion
) -> Generator[GraspStep, None, GraspOutcome]:
    """The control steps of a grasp of ``object_name`` from where the gripper is; the
    generator's return value (``yield from``) is the outcome."""
    rest_z_world = float(arm.object_position_world(object_name)[2])
    grasp_ws = arm.grasp_point_ws(object_name)
    above_ws = grasp_ws + np.array([0.0, 0.0, motion.clearance_m])
    start_ws = arm.ee_position()
    rise_ws = np.array([start_ws[0], start_ws[1], max(start_ws[2], above_ws[2])])
    target = arm.target_position
    for waypoint in (rise_ws, above_ws):
        target = yield from _move(arm, GraspPhase.APPROACH, target, waypoint, motion, False)
    target = yield from _move(arm, GraspPhase.DESCEND, target, grasp_ws, motion, False)
    for _ in range(motion.max_close_steps):
        yield _step(arm, GraspPhase.CLOSE, target, True)
        if arm.gripper_settled():
            break
    lifted_ws = target + np.array([0.0, 0.0, motion.lift_m])
    yield from _move(arm, GraspPhase.LIFT, target, lifted_ws, motion, True)
    lift = float(arm.object_position_world(object_name)[2]) - rest_z_world
    return GraspOutcome(object_name, lift, arm.holds(object_name))


def _move(
    arm: GraspingArm,
    phase: GraspPhase,
    target: Vec3,
    waypoint: Vec3,
    motion: GraspMotion,
    closed: bool,
) -> Generator[GraspStep, None, Vec3]:
    """Move the target toward ``waypoint`` at the phase's speed until the grip site has
    settled there (or ``max_move_steps``); returns the final target."""
    max_step = {
        GraspPhase.APPROACH: motion.approach_step_m,
        GraspPhase.DESCEND: motion.descend_step_m,
        GraspPhase.LIFT: motion.lift_step_m,
    }[phase]
    for _ in range(motion.max_move_steps):
        error = waypoint - target
        dist = float(np.linalg.norm(error))
        target = target + (error if dist <= max_step else error * (max_step / dist))
        step = _step(arm, phase, target, closed)
        yield step
        off = float(np.linalg.norm(np.asarray(step.ee_position_ws) - waypoint))
        if dist <= max_step and off < motion.tolerance_m and arm.ee_speed() < motion.settled_speed:
            break
    return target


def _step(arm: GraspingArm, phase: GraspPhase, target: Vec3, closed: bool) -> GraspStep:
    achieved = arm.step_to(target, close_gripper=closed)
    x, y, z = (float(v) for v in achieved)
    return GraspStep(phase, (x, y, z), arm.gripper_closure())
