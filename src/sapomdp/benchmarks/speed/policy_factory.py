"""How the decision-quality runs make the planner under test, and the pomdp-py one."""

from __future__ import annotations

from sapomdp.autonomy.arbitration import ArbitrationMode
from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.planners import PolicyFactory
from sapomdp.core.policy import Policy
from sapomdp.solvers.pomcp import POMCPSolver


def pomdp_py_factory(decision_s: float) -> PolicyFactory:
    """pomdp-py's POMCP in the SAPOMDP, planning ``decision_s`` s per decision, at the
    configuration's depth and UCB constant, with fixed arbitration."""
    from sapomdp.benchmarks.speed.pomdp_py_models import PomdpPyPOMCPPolicy

    def make(
        config: SAConfig, model: SharedAutonomyPOMDP, seed: int
    ) -> tuple[Policy[GoalBelief], ArbitrationMode]:
        p = config.planner
        depth = POMCPSolver(max_depth=p.max_depth).effective_depth(model.discount)
        policy = PomdpPyPOMCPPolicy(
            model,
            max_depth=depth,
            exploration_constant=p.exploration_constant,
            planning_time=decision_s,
            seed=seed % 2**32,
        )
        return policy, ArbitrationMode.FIXED

    return make
