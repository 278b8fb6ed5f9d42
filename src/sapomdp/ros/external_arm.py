"""External mode's arm: velocity commands published, achieved end-effector poses received."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from sapomdp.autonomy.arm import Vec3 as Array3
from sapomdp.errors import UserError
from sapomdp.ros.bridge import Vec3


class ExternalArm:
    """An :class:`~sapomdp.autonomy.arm.ArmBackend` over topics: commands out, poses in.

    ``apply`` publishes the displacement as a velocity (``displacement / dt``, m/s, workspace
    frame) and waits up to ``settle_s`` for a pose newer than the command; it returns the newest
    pose. ``reset`` cannot move a real arm: it waits up to ``first_pose_timeout_s`` for the first
    pose and returns it (the belief then starts where the arm is).

    It also senses the scene (:class:`~sapomdp.autonomy.arm.ObjectSensingArm`): the latest
    object set fed to :meth:`on_objects` (the node's object topic) is what
    :meth:`scene_objects_ws` returns, so the loop's goals follow it (docs/moving-goals.md).
    """

    def __init__(
        self,
        publish_velocity: Callable[[Vec3], None],
        dt: float,
        settle_s: float,
        stop: threading.Event,
        first_pose_timeout_s: float = 10.0,
    ) -> None:
        self._publish = publish_velocity
        self._dt = dt
        self._settle_s = settle_s
        self._stop = stop
        self._first_timeout = first_pose_timeout_s
        self._cond = threading.Condition()
        self._pose: Array3 | None = None
        self._pose_seq = 0
        self._objects: dict[str, Array3] | None = None

    def on_pose(self, position: Sequence[float]) -> None:
        """Feed a received end-effector position (m, workspace frame)."""
        with self._cond:
            self._pose = np.asarray(position, dtype=np.float64)
            self._pose_seq += 1
            self._cond.notify_all()

    def on_objects(self, objects: Mapping[str, Sequence[float]]) -> None:
        """Feed the objects present now: name → position (m, workspace frame, the object's
        centre as in ``scene.objects[].position``); it replaces the previous set."""
        latest = {name: np.asarray(p, dtype=np.float64) for name, p in objects.items()}
        with self._cond:
            self._objects = latest

    def scene_objects_ws(self) -> dict[str, Array3] | None:
        """The latest object set fed to :meth:`on_objects` (``None``: none yet; the
        configured goals stay)."""
        with self._cond:
            if self._objects is None:
                return None
            return {name: p.copy() for name, p in self._objects.items()}

    def _wait_for(self, seq: int, timeout_s: float) -> Array3 | None:
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while self._pose_seq <= seq and not self._stop.is_set():
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    break
                self._cond.wait(min(remaining, 0.1))
            return None if self._pose is None else self._pose.copy()

    def reset(self, ee_start_ws: Array3) -> Array3:
        pose = self._wait_for(0, self._first_timeout)
        if pose is None:
            raise UserError(
                f"external mode: no end-effector pose arrived within {self._first_timeout} s; "
                "is the arm publishing geometry_msgs/PoseStamped on ~pose_topic?"
            )
        return pose

    def ee_position(self) -> Array3:
        with self._cond:
            if self._pose is None:
                raise RuntimeError("no end-effector pose received yet")
            return self._pose.copy()

    def apply(self, displacement_ws: Array3) -> Array3:
        d = np.asarray(displacement_ws, dtype=np.float64)
        with self._cond:
            seq = self._pose_seq
        self._publish((float(d[0]) / self._dt, float(d[1]) / self._dt, float(d[2]) / self._dt))
        pose = self._wait_for(seq, self._settle_s)
        assert pose is not None  # reset() guaranteed a first pose
        return pose

    def close(self) -> None:
        self._publish((0.0, 0.0, 0.0))
