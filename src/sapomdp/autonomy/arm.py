"""The arm protocols: what the shared-control loop (and its observers) need from an arm; the
backends in :mod:`sapomdp.robot` implement them.

All positions and displacements are in the **SAPOMDP workspace frame**, in metres (the paper's
``[0, 2] × [-1, 1] × [0, 2]`` box). A backend that simulates or drives a real arm converts to
and from its own frame.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

Vec3 = NDArray[np.float64]


@runtime_checkable
class ArmBackend(Protocol):
    """A Cartesian end-effector interface, one control step (Δt) per :meth:`apply`."""

    def reset(self, ee_start_ws: Vec3) -> Vec3:
        """Move (or teleport) the end effector to ``ee_start_ws`` (m); return where it is."""
        ...

    def ee_position(self) -> Vec3:
        """The achieved end-effector position in the workspace frame, in m."""
        ...

    def apply(self, displacement_ws: Vec3) -> Vec3:
        """Command a displacement (m, workspace frame) for one control step; return the achieved
        end-effector position after the step."""
        ...

    def close(self) -> None:
        """Release simulator or hardware resources. Idempotent."""
        ...


@runtime_checkable
class ObjectSensingArm(Protocol):
    """An arm that knows where the scene's objects are now (the simulated arm's bodies, an
    object-pose topic); the loop's goal points follow them (docs/moving-goals.md)."""

    def scene_objects_ws(self) -> Mapping[str, Vec3] | None:
        """Each object present now: name → position (3,), m, workspace frame, in the reference
        point of ``scene.objects[].position``; ``None`` when nothing has been observed yet
        (the configured goals stay)."""
        ...


@runtime_checkable
class RenderableArm(Protocol):
    """An arm that can draw its scene (for videos)."""

    def render_frame(
        self, tints: dict[str, tuple[float, float, float, float]], lines: list[str]
    ) -> NDArray[np.uint8]:
        """An RGB frame (H×W×3) with each named object tinted and ``lines`` drawn on it."""
        ...
