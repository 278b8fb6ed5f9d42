"""Assistance baselines for goal-directed shared autonomy.

- :class:`HindsightSolver` — hindsight optimisation / QMDP over goals (Javdani, Srinivasa &
  Bagnell 2015): ``a = argmax_a Σ_g b(g)·Q_g(x, a)``. Its grasp rule follows from the model's
  ``Q_g(x, grasp)`` (``+R`` on the goal within reach, ``−P`` on another): it grasps the object
  ``j`` within reach once ``b(j)·R − (1 − b(j))·P`` beats waiting a step.
- :class:`BlendSolver` — predict-then-blend (Dragan & Srinivasa 2013): head for the most likely
  goal, with an arbitration weight that grows with the confidence in it; grasp it once it is
  within reach and its probability is at least ``grasp_confidence``.
- :class:`TeleopSolver` — no assistance: the robot stays and the operator drives (and asks for
  the grasp).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from sapomdp.core.belief import CategoricalBelief

BeliefT_contra = TypeVar("BeliefT_contra", contravariant=True)


class GoalBeliefLike(Protocol):
    @property
    def ee(self) -> NDArray[np.float64]: ...

    @property
    def goals(self) -> CategoricalBelief: ...


class GoalDirectedModel(Protocol):
    """What the baselines need from a goal-directed model (SharedAutonomyPOMDP has it)."""

    @property
    def n_goals(self) -> int: ...

    def goal_q_values(self, ee: NDArray[np.float64]) -> NDArray[np.float64]: ...

    def greedy_action(self, ee: NDArray[np.float64], goal: int) -> int: ...

    def reached(self, ee: NDArray[np.float64]) -> int | None: ...

    @property
    def grasp(self) -> int:
        """The index of the ``grasp`` action."""
        ...


@dataclass(frozen=True)
class HindsightSolver:
    """QMDP over goals; no parameters."""

    def solve(self, model: GoalDirectedModel) -> HindsightPolicy:
        return HindsightPolicy(model)


@dataclass(frozen=True)
class HindsightPolicy:
    model: GoalDirectedModel

    def for_model(self, model: GoalDirectedModel) -> HindsightPolicy:
        """Hindsight optimisation over ``model``'s goals (it plans afresh at every step)."""
        return dataclasses.replace(self, model=model)

    def action(self, belief: GoalBeliefLike) -> int:
        return self.action_info(belief)[0]

    def action_info(self, belief: GoalBeliefLike) -> tuple[int, dict[str, Any]]:
        start = time.perf_counter()
        q = self.model.goal_q_values(belief.ee)  # (N, A)
        expected = belief.goals.probs @ q
        action = int(np.argmax(expected))
        return action, {"q_values": expected.tolist(), "planning_s": time.perf_counter() - start}


@dataclass(frozen=True)
class BlendSolver:
    """Predict-then-blend. ``α = clip((b_max − 1/N) / (1 − 1/N), 0, max_weight)``; grasps the
    most likely goal when it is within reach and ``b_max ≥ grasp_confidence``."""

    max_weight: float = 1.0
    grasp_confidence: float = 0.9

    def __post_init__(self) -> None:
        if not 0.0 < self.grasp_confidence <= 1.0:
            raise ValueError(f"grasp_confidence must be in (0, 1], got {self.grasp_confidence}")

    def solve(self, model: GoalDirectedModel) -> BlendPolicy:
        return BlendPolicy(model, self.max_weight, self.grasp_confidence)


@dataclass(frozen=True)
class WeightedAction:
    """A decision with the share of the command the policy asks for.

    Attributes:
        action: the action index.
        arbitration_weight: α in [0, 1], the robot's share of the command
            (:class:`~sapomdp.autonomy.arbitration.Arbitrator`'s confidence mode).
        info: what the planner reports about it (recorded in ``timings.jsonl``).
    """

    action: int
    arbitration_weight: float
    info: dict[str, Any]


@runtime_checkable
class WeightedPolicy(Protocol[BeliefT_contra]):
    """A policy that also chooses the arbitration weight (predict-then-blend)."""

    def action(self, belief: BeliefT_contra) -> int: ...

    def action_info(self, belief: BeliefT_contra) -> tuple[int, dict[str, Any]]: ...

    def weighted_action(self, belief: BeliefT_contra) -> WeightedAction: ...


@dataclass(frozen=True)
class BlendPolicy:
    model: GoalDirectedModel
    max_weight: float
    grasp_confidence: float

    def for_model(self, model: GoalDirectedModel) -> BlendPolicy:
        """Predict-then-blend toward ``model``'s goals (it plans afresh at every step)."""
        return dataclasses.replace(self, model=model)

    def action(self, belief: GoalBeliefLike) -> int:
        return self.weighted_action(belief).action

    def action_info(self, belief: GoalBeliefLike) -> tuple[int, dict[str, Any]]:
        decision = self.weighted_action(belief)
        return decision.action, decision.info

    def weighted_action(self, belief: GoalBeliefLike) -> WeightedAction:
        """Toward the most likely goal (or its grasp), with ``α`` from the confidence in it."""
        start = time.perf_counter()
        probs = belief.goals.probs
        goal = int(np.argmax(probs))
        n = len(probs)
        confidence = (probs[goal] - 1.0 / n) / (1.0 - 1.0 / n) if n > 1 else 1.0
        weight = float(np.clip(confidence, 0.0, self.max_weight))
        at_goal = self.model.reached(belief.ee) == goal
        if at_goal and probs[goal] >= self.grasp_confidence:
            action = self.model.grasp
        else:
            action = self.model.greedy_action(belief.ee, goal)
        info = {"predicted_goal": goal, "arbitration_weight": weight}
        info["planning_s"] = time.perf_counter() - start
        return WeightedAction(action, weight, info)


@dataclass(frozen=True)
class TeleopSolver:
    """No assistance."""

    def solve(self, model: object) -> TeleopPolicy:
        return TeleopPolicy()


@dataclass(frozen=True)
class TeleopPolicy:
    def for_model(self, model: object) -> TeleopPolicy:
        """No assistance in any model."""
        return self

    def action(self, belief: object) -> int:
        return 0

    def action_info(self, belief: object) -> tuple[int, dict[str, Any]]:
        return 0, {"planning_s": 0.0}
