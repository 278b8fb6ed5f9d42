"""Build the configured assistance policy for a shared-autonomy model."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from sapomdp.autonomy.arbitration import ArbitrationMode, arbitration_mode
from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.grid import GridPBVISolver
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.config import GraspValue, PlannerBackend, PlannerKind, Rollout, SAConfig
from sapomdp.core.policy import Policy
from sapomdp.solvers.assistance import BlendSolver, HindsightSolver, TeleopSolver
from sapomdp.solvers.momdp_pbvi import MOMDPPBVISolver
from sapomdp.solvers.pomcp import POMCPSolver, RolloutPolicy, SearchBackend

#: Builds the policy for a model: ``(config, model, planner_seed) -> (policy, arbitration)``
#: (:func:`make_policy`; :func:`sapomdp.assembly.build` takes another, e.g. a replay's wrapper
#: or the bench's pomdp-py planner).
PolicyFactory = Callable[
    [SAConfig, SharedAutonomyPOMDP, int], tuple[Policy[GoalBelief], ArbitrationMode]
]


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
            exact_root_values=p.grasp_value is GraspValue.EXACT,
        )
        return solver.solve(model), arbitration_mode(p.kind)
    if p.kind is PlannerKind.HINDSIGHT:
        return HindsightSolver().solve(model), arbitration_mode(p.kind)
    if p.kind is PlannerKind.PBVI:
        pbvi = GridPBVISolver(
            anchor=config.scene.ee_start,
            resolution=p.pbvi_resolution,
            margin=p.pbvi_margin,
            solver=MOMDPPBVISolver(
                max_time_s=p.pbvi_time_s if p.pbvi_time_s > 0 else math.inf,
                max_iterations=p.pbvi_iterations,
                max_beliefs=p.pbvi_beliefs,
                seed=seed,
            ),
        )
        return pbvi.solve(model), arbitration_mode(p.kind)
    if p.kind is PlannerKind.BLEND:
        return BlendSolver().solve(model), arbitration_mode(p.kind)
    return TeleopSolver().solve(model), arbitration_mode(p.kind)
