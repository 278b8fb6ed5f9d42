"""Arbitration: how the operator's input and the robot's action combine into one command.

- :func:`fixed_blend` — the default for assisting planners: the robot acts alone while the
  operator is silent; while a key is held, ``(1 − α)·u + α·a`` with a fixed weight α.
- predict-then-blend (Dragan & Srinivasa 2013) uses a confidence-dependent α and always blends;
  the ``blend`` policy returns that α with its action
  (:meth:`~sapomdp.solvers.assistance.BlendPolicy.weighted_action`), and
  :func:`blend_with_weight` applies it.
- direct teleoperation: the operator's input alone.

:class:`Arbitrator` is the loop's part that holds the choice (mode, fixed α, and from when the
robot acts on its own); :func:`sapomdp.assembly.build` makes it from the configuration.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from enum import StrEnum

from sapomdp.autonomy.config import AssistFrom, PlannerKind
from sapomdp.autonomy.geometry import FloatArray


class ArbitrationMode(StrEnum):
    FIXED = "fixed"  #: robot alone when silent, fixed α while the operator presses
    CONFIDENCE = "confidence"  #: α from the policy's confidence, always blended
    OPERATOR_ONLY = "operator_only"  #: direct teleoperation


def arbitration_mode(kind: PlannerKind) -> ArbitrationMode:
    """How the actions of a ``kind`` planner are arbitrated with the operator's input."""
    if kind is PlannerKind.BLEND:
        return ArbitrationMode.CONFIDENCE
    if kind is PlannerKind.TELEOP:
        return ArbitrationMode.OPERATOR_ONLY
    return ArbitrationMode.FIXED


def fixed_blend(
    input_dir: FloatArray, action_dir: FloatArray, pressed: bool, weight: float, step: float
) -> FloatArray:
    """Command displacement (m) for one step. ``weight`` α is the robot's share while pressed."""
    if not pressed:
        return step * action_dir
    return step * ((1.0 - weight) * input_dir + weight * action_dir)


def blend_with_weight(
    input_dir: FloatArray, action_dir: FloatArray, weight: float, step: float
) -> FloatArray:
    """``step·((1 − α)·u + α·a)`` regardless of whether the operator pressed (u = 0 then)."""
    return step * ((1.0 - weight) * input_dir + weight * action_dir)


@dataclass(frozen=True)
class Arbitrator:
    """How the loop combines the operator's input with the robot's action.

    Attributes:
        mode: fixed blend, confidence blend or direct teleoperation.
        weight: α of the fixed blend, the robot's share while the operator presses, in [0, 1].
        assist_from: from when in an episode the robot acts on its own.
    """

    mode: ArbitrationMode
    weight: float
    assist_from: AssistFrom = AssistFrom.START

    @property
    def robot_acts(self) -> bool:
        """The robot's action enters the command (every mode but direct teleoperation)."""
        return self.mode is not ArbitrationMode.OPERATOR_ONLY

    def robot_waits(self, operator_has_acted: bool) -> bool:
        """The robot holds still and grasps nothing: ``assist_from = "first_input"`` and the
        operator has not acted yet this episode."""
        return self.assist_from is AssistFrom.FIRST_INPUT and not operator_has_acted

    def direct(self) -> Arbitrator:
        """This arbitrator switched to direct teleoperation (assistance off)."""
        return dataclasses.replace(self, mode=ArbitrationMode.OPERATOR_ONLY)

    def command(
        self,
        operator_dir: FloatArray,
        pressed: bool,
        action_dir: FloatArray,
        step: float,
        confidence_weight: float | None,
    ) -> FloatArray:
        """The displacement (m) for the operator's displacement ``operator_dir`` and the
        robot's ``action_dir``, both in units of ``step`` m; ``confidence_weight`` is the α
        the policy chose (needed in the ``confidence`` mode).

        Raises:
            ValueError: ``confidence`` mode without the policy's α.
        """
        if self.mode is ArbitrationMode.OPERATOR_ONLY:
            return step * operator_dir
        if self.mode is ArbitrationMode.CONFIDENCE:
            if confidence_weight is None:
                raise ValueError("confidence arbitration needs a policy that reports its weight")
            return blend_with_weight(operator_dir, action_dir, confidence_weight, step)
        return fixed_blend(operator_dir, action_dir, pressed, self.weight, step)
