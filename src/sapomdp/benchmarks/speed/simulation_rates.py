"""POMCP simulations per second: sapomdp's numba and Python backends against pomdp-py's POMCP,
on Tiger and on the 3-object shared-autonomy POMDP (same depth, discount, UCB constant and
simulation count per decision)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.belief_filter import make_belief_filter
from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.benchmarks.speed.settings import BenchSettings
from sapomdp.core.belief import CategoricalBelief
from sapomdp.problems.tiger import Tiger
from sapomdp.solvers.pomcp import POMCPSolver, RolloutPolicy, SearchBackend

TIGER_DEPTH = 20
TIGER_EXPLORATION = 100.0  #: UCB constant on Tiger (rewards span −100..10)


def sa_setup(config: SAConfig) -> tuple[SharedAutonomyPOMDP, GoalBelief]:
    """The paper's 3-object SAPOMDP and the belief at the start of an episode."""
    model = SharedAutonomyPOMDP.from_config(config)
    belief = make_belief_filter(config, model).initial(
        np.asarray(config.scene.ee_start, dtype=np.float64)
    )
    return model, belief


def median_rate(plan: Callable[[], int], repeats: int, warm_up: bool = True) -> float:
    """Median simulations/s over ``repeats`` timed decisions (after one untimed warm-up:
    compiled code loaded, caches filled). ``plan`` runs one decision and returns its
    simulation count."""
    if warm_up:
        plan()
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        sims = plan()
        rates.append(sims / (time.perf_counter() - start))
    return float(statistics.median(rates))


def _sapomdp_rate(
    model: Any, belief: Any, backend: SearchBackend, sims: int, repeats: int, **kw: Any
) -> float:
    planner = POMCPSolver(max_simulations=sims, backend=backend, **kw).solve(model)
    return median_rate(lambda: int(planner.action_info(belief)[1]["simulations"]), repeats)


def tiger_rates(s: BenchSettings) -> dict[str, float]:
    """Simulations/s on Tiger at the uniform belief: ``numba``, ``python``, ``pomdp_py``."""
    import pomdp_py
    from pomdp_py.problems.tiger.tiger_problem import TigerProblem

    kw: dict[str, Any] = {
        "max_depth": TIGER_DEPTH,
        "horizon_epsilon": 0.0,
        "exploration_constant": TIGER_EXPLORATION,
        "rollout": RolloutPolicy.RANDOM,
    }
    tiger, uniform = Tiger(), CategoricalBelief.uniform(2)
    out = {
        "numba": _sapomdp_rate(tiger, uniform, SearchBackend.NUMBA, s.tiger_sims, s.repeats, **kw),
        "python": _sapomdp_rate(
            tiger, uniform, SearchBackend.PYTHON, s.tiger_sims_python, s.repeats, **kw
        ),
    }
    problem = TigerProblem.create("tiger-left", 0.5, 0.15)
    problem.agent.set_belief(
        pomdp_py.Particles.from_histogram(problem.agent.belief, num_particles=1000), prior=True
    )
    planner = pomdp_py.POMCP(
        max_depth=TIGER_DEPTH,
        discount_factor=0.95,
        num_sims=s.tiger_sims,
        exploration_const=TIGER_EXPLORATION,
        rollout_policy=problem.agent.policy_model,
        show_progress=False,
    )

    def plan() -> int:
        problem.agent.tree = None
        planner.plan(problem.agent)
        return int(planner.last_num_sims)

    out["pomdp_py"] = median_rate(plan, s.repeats, warm_up=False)
    return out


def sa_rates(s: BenchSettings, config: SAConfig) -> dict[str, float]:
    """Simulations/s on the SAPOMDP at the start belief (``numba``, ``python``, ``pomdp_py``),
    the median simulations in one 0.1 s numba decision (``sims_per_decision_100ms``) and the
    search depth in steps (``depth``)."""
    from sapomdp.benchmarks.speed.pomdp_py_models import PomdpPyPOMCPPolicy

    model, belief = sa_setup(config)
    p = config.planner
    depth = POMCPSolver(max_depth=p.max_depth).effective_depth(model.discount)
    kw: dict[str, Any] = {"max_depth": p.max_depth, "exploration_constant": p.exploration_constant}
    out = {
        "numba": _sapomdp_rate(model, belief, SearchBackend.NUMBA, s.sa_sims, s.repeats, **kw),
        "python": _sapomdp_rate(
            model, belief, SearchBackend.PYTHON, s.sa_sims_python, s.repeats, **kw
        ),
    }
    reference = PomdpPyPOMCPPolicy(
        model, max_depth=depth, exploration_constant=p.exploration_constant, num_sims=s.sa_sims
    )
    out["pomdp_py"] = median_rate(
        lambda: reference.action_info(belief)[1]["simulations"], 1, warm_up=False
    )
    timed = POMCPSolver(
        max_simulations=10**9, max_time_s=0.1, backend=SearchBackend.NUMBA, **kw
    ).solve(model)
    counts = [timed.action_info(belief)[1]["simulations"] for _ in range(s.repeats + 1)][1:]
    out["sims_per_decision_100ms"] = float(statistics.median(counts))
    out["depth"] = float(depth)
    return out
