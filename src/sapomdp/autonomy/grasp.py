"""The grasp protocol: an arm that can pick up a scene object, one control step at a time.

A grasp runs as ordinary control steps of the arm (``dt`` each) in four phases: *approach*
(move over the object's grasp point), *descend* (down to the grasp pose), *close* (close the
gripper and wait until the fingers have stopped) and *lift* (raise the gripper). The caller
iterates :meth:`GraspingArm.grasp_steps` to run it, so it can record or render every step, and
then asks :meth:`GraspingArm.grasp_outcome` what happened. Positions are in the SAPOMDP
workspace frame, m.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol, runtime_checkable


class GraspPhase(StrEnum):
    """The phase a grasp control step belongs to."""

    APPROACH = "approach"
    DESCEND = "descend"
    CLOSE = "close"
    LIFT = "lift"


@dataclass(frozen=True)
class GraspStep:
    """One control step of a grasp, after the step.

    Attributes:
        phase: the phase the step belongs to.
        ee_position_ws: the achieved end-effector (grip site) position, workspace frame, m.
        gripper_closure: how far the fingers have closed, 0 = fully open .. 1 = fully closed
            (fingers stopped by an object stay below 1).
    """

    phase: GraspPhase
    ee_position_ws: tuple[float, float, float]
    gripper_closure: float


@dataclass(frozen=True)
class GraspOutcome:
    """What a finished grasp achieved.

    Attributes:
        object_name: the object the grasp was aimed at.
        lift_height_m: how far the object rose above its resting height (its body position at
            the start of the grasp), m; ``None`` on an arm without physics.
        held: whether the object is in the gripper at the end: touched by both fingers and off
            the table (always ``True`` on an arm without physics).
    """

    object_name: str
    lift_height_m: float | None
    held: bool


@runtime_checkable
class GraspingArm(Protocol):
    """An arm that can grasp and lift a named scene object."""

    def grasp_steps(self, object_name: str) -> Iterator[GraspStep]:
        """The grasp of ``object_name`` from where the gripper is; each ``next()`` runs one
        control step and returns it. The grasp is over when the iterator is exhausted.

        Raises:
            KeyError: no object of that name (raised by the call, before any step).
        """
        ...

    def grasp_outcome(self) -> GraspOutcome:
        """The outcome of the last grasp, once its steps are exhausted.

        Raises:
            RuntimeError: no grasp has finished since the last reset.
        """
        ...


def finished(outcome: GraspOutcome | None) -> GraspOutcome:
    """``outcome``, the result of the last grasp an arm ran.

    Raises:
        RuntimeError: ``None``: no grasp has finished since the last reset.
    """
    if outcome is None:
        raise RuntimeError("no finished grasp: exhaust grasp_steps() first")
    return outcome
