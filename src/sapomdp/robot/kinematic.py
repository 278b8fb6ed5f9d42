"""A point end effector: commanded displacements, speed-limited and clipped to the workspace.

It grasps symbolically (:class:`~sapomdp.autonomy.grasp.GraspingArm`): a grasp takes no control
steps, holds the object and reports no lift height.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from sapomdp.autonomy.arm import Vec3
from sapomdp.autonomy.grasp import GraspOutcome, GraspStep, finished


@dataclass
class KinematicArm:
    """The fast backend: the end effector moves exactly as commanded, within limits.

    Args:
        workspace_low: lower corner of the workspace box (m, workspace frame).
        workspace_high: upper corner of the workspace box (m).
        max_step: largest displacement per control step (m); longer commands are scaled down.
    """

    workspace_low: Vec3
    workspace_high: Vec3
    max_step: float
    _ee: Vec3 = field(init=False, repr=False)
    _grasp_outcome: GraspOutcome | None = field(init=False, repr=False, default=None)

    def __post_init__(self) -> None:
        self.workspace_low = np.asarray(self.workspace_low, dtype=np.float64)
        self.workspace_high = np.asarray(self.workspace_high, dtype=np.float64)
        if self.max_step <= 0 or not np.isfinite(self.max_step):
            raise ValueError(f"max_step must be a positive number of metres, got {self.max_step}")
        self._ee = (self.workspace_low + self.workspace_high) / 2.0

    def reset(self, ee_start_ws: Vec3) -> Vec3:
        self._grasp_outcome = None
        self._ee = np.clip(
            np.asarray(ee_start_ws, dtype=np.float64), self.workspace_low, self.workspace_high
        )
        return self._ee.copy()

    def ee_position(self) -> Vec3:
        return self._ee.copy()

    def apply(self, displacement_ws: Vec3) -> Vec3:
        d = np.asarray(displacement_ws, dtype=np.float64)
        if d.shape != (3,) or not np.isfinite(d).all():
            raise ValueError(f"displacement must be 3 finite numbers in m, got {d.tolist()}")
        length = float(np.linalg.norm(d))
        if length > self.max_step:
            d = d * (self.max_step / length)
        self._ee = np.clip(self._ee + d, self.workspace_low, self.workspace_high)
        return self._ee.copy()

    def grasp_steps(self, object_name: str) -> Iterator[GraspStep]:
        """A symbolic grasp: no control steps; the outcome (held, no lift height) is ready once
        the (empty) iterator is exhausted."""
        return self._symbolic_grasp(object_name)

    def _symbolic_grasp(self, object_name: str) -> Iterator[GraspStep]:
        self._grasp_outcome = GraspOutcome(object_name, lift_height_m=None, held=True)
        yield from ()

    def grasp_outcome(self) -> GraspOutcome:
        """The outcome of the last grasp.

        Raises:
            RuntimeError: no grasp has finished since the last reset.
        """
        return finished(self._grasp_outcome)

    def close(self) -> None:
        return None
