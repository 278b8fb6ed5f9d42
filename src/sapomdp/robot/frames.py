"""The rigid transform between a simulator's world frame and the SAPOMDP workspace frame.

The workspace frame is the paper's box ``[0, 2] × [-1, 1] × [0, 2]`` m (x forward, away from the
robot; y to the robot's left; z up). A simulator places the robot and table in its own *world*
frame; :class:`WorkspaceFrame` is the one place where the two are related, so every conversion
is explicit and tested:

``p_world = R_z(yaw) · p_ws + origin_world``  and  ``p_ws = R_z(yaw)ᵀ · (p_world − origin_world)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from sapomdp.autonomy.arm import Vec3


def _vec3(value: ArrayLike, what: str) -> Vec3:
    v = np.asarray(value, dtype=np.float64)
    if v.shape != (3,) or not np.isfinite(v).all():
        raise ValueError(f"{what} must be 3 finite numbers in m, got {np.asarray(value).tolist()}")
    return v


@dataclass(frozen=True)
class WorkspaceFrame:
    """Workspace frame expressed in the simulator world frame.

    Args:
        origin_world: where the workspace origin ``(0, 0, 0)`` sits in the world frame, in m.
        yaw: rotation of the workspace axes about the world z axis, in rad (0 = axes aligned).
    """

    origin_world: tuple[float, float, float]
    yaw: float = 0.0

    def __post_init__(self) -> None:
        _vec3(self.origin_world, "origin_world")
        if not math.isfinite(self.yaw):
            raise ValueError(f"yaw must be a finite angle in rad, got {self.yaw}")

    @property
    def rotation(self) -> np.ndarray:
        """``R_z(yaw)``: maps workspace-frame vectors to world-frame vectors (3×3)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def to_world(self, p_ws: ArrayLike) -> Vec3:
        """A point in the workspace frame (m) → the same point in the world frame (m)."""
        return self.rotation @ _vec3(p_ws, "p_ws") + np.asarray(self.origin_world, dtype=np.float64)

    def to_workspace(self, p_world: ArrayLike) -> Vec3:
        """A point in the world frame (m) → the same point in the workspace frame (m)."""
        offset = _vec3(p_world, "p_world") - np.asarray(self.origin_world, dtype=np.float64)
        return self.rotation.T @ offset

    def vector_to_world(self, v_ws: ArrayLike) -> Vec3:
        """A displacement in the workspace frame (m) → world frame (m); no translation."""
        return self.rotation @ _vec3(v_ws, "v_ws")

    def vector_to_workspace(self, v_world: ArrayLike) -> Vec3:
        """A displacement in the world frame (m) → workspace frame (m); no translation."""
        return self.rotation.T @ _vec3(v_world, "v_world")
