"""Build the configured assistance policy for a shared-autonomy model."""

from __future__ import annotations

from enum import StrEnum
from typing import Any

from sapomdp.autonomy.grid import GridPBVISolver
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.config import PlannerBackend, PlannerKind, Rollout, SAConfig
from sapomdp.core.policy import Policy
from sapomdp.solvers.assistance import BlendSolver, HindsightSolver, TeleopSolver
from sapomdp.solvers.momdp_pbvi import MOMDPPBVISolver
from sapomdp.solvers.pomcp import POMCPSolver, RolloutPolicy, SearchBackend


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


def make_policy(
    config: SAConfig, model: SharedAutonomyPOMDP, seed: int
) -> tuple[Policy[Any], ArbitrationMode]:
    """The policy for ``config.planner`` and how its actions are arbitrated with the input."""
    p = config.planner
    if p.kind is PlannerKind.POMCP:
        solver = POMCPSolver(
            max_simulations=p.budget_simulations,
            max_time_s=p.budget_seconds if p.budget_seconds > 0 else None,
            max_depth=p.max_depth,
            exploration_constant=p.exploration_constant,
            rollout=RolloutPolicy.MODEL if p.rollout is Rollout.GREEDY else RolloutPolicy.RANDOM,
            seed=seed,
            backend=(
                SearchBackend.NUMBA if p.backend is PlannerBackend.NUMBA else SearchBackend.PYTHON
            ),
        )
        return solver.solve(model), arbitration_mode(p.kind)
    if p.kind is PlannerKind.HINDSIGHT:
        return HindsightSolver().solve(model), arbitration_mode(p.kind)
    if p.kind is PlannerKind.PBVI:
        pbvi = GridPBVISolver(
            anchor=config.scene.ee_start,
            resolution=p.pbvi_resolution,
            margin=p.pbvi_margin,
            solver=MOMDPPBVISolver(max_time_s=p.pbvi_time_s, max_beliefs=p.pbvi_beliefs, seed=seed),
        )
        return pbvi.solve(model), arbitration_mode(p.kind)
    if p.kind is PlannerKind.BLEND:
        return BlendSolver().solve(model), arbitration_mode(p.kind)
    return TeleopSolver().solve(model), arbitration_mode(p.kind)
