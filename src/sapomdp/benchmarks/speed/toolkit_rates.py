"""POMCP simulations per second on RockSample(7, 8) and Tag: sapomdp's compiled search on its
tabular models against pomdp-py's POMCP on pomdp-py's own RockSample (its pure-Python module
and its Cython build) and Tag (its ``world0``, the standard 29-cell map).

Both planners search to the same depth (:data:`DEPTH`, the DESPOT library's POMCP default) with
the same discount, UCB constant, random rollouts and simulations per decision, from the start
belief, with a fresh tree per decision. sapomdp draws root states from the exact belief;
pomdp-py from :data:`PARTICLES` particles of it. The numba search is also run for 0.1 s
decisions (``sims_per_decision_100ms``), the setting the DESPOT library was measured at.
"""

from __future__ import annotations

import random
import statistics
from typing import Any

import numpy as np

from sapomdp.benchmarks.speed.settings import BenchSettings
from sapomdp.benchmarks.speed.simulation_rates import median_rate
from sapomdp.core.belief import CategoricalBelief
from sapomdp.problems.rocksample import RockSample, rocksample
from sapomdp.problems.tag import N_CELLS, N_STATES, tag
from sapomdp.solvers.pomcp import POMCPSolver, RolloutPolicy, SearchBackend

DEPTH = 90  #: search depth, steps (DESPOT's POMCP default ``search_depth``)
EXPLORATION = 20.0  #: UCB1 constant for both problems (rewards span −10..10)
PARTICLES = 1000  #: pomdp-py's root particles, drawn from the start belief
DISCOUNT = 0.95
TIMED_DECISION_S = 0.1


def _numba_rates(model: Any, belief: CategoricalBelief, s: BenchSettings) -> dict[str, float]:
    common: dict[str, Any] = {
        "max_depth": DEPTH,
        "horizon_epsilon": 0.0,
        "exploration_constant": EXPLORATION,
        "rollout": RolloutPolicy.RANDOM,
        "backend": SearchBackend.NUMBA,
    }
    planner = POMCPSolver(max_simulations=s.toolkit_sims, **common).solve(model)
    rate = median_rate(lambda: int(planner.action_info(belief)[1]["simulations"]), s.repeats)
    timed = POMCPSolver(max_simulations=10**9, max_time_s=TIMED_DECISION_S, **common).solve(model)
    counts = [timed.action_info(belief)[1]["simulations"] for _ in range(s.repeats + 1)][1:]
    return {"numba": rate, "sims_per_decision_100ms": float(statistics.median(counts))}


def _pomdp_py_rate(agent: Any, rollout_policy: Any, s: BenchSettings) -> float:
    import pomdp_py

    planner = pomdp_py.POMCP(
        max_depth=DEPTH,
        discount_factor=DISCOUNT,
        num_sims=s.toolkit_sims,
        exploration_const=EXPLORATION,
        rollout_policy=rollout_policy,
        show_progress=False,
    )
    prior = agent.belief

    def plan() -> int:
        agent.set_belief(prior, prior=True)
        agent.tree = None
        planner.plan(agent)
        return int(planner.last_num_sims)

    return median_rate(plan, s.repeats, warm_up=False)


def _pomdp_py_rocksample(model: RockSample, cython: bool) -> Any:
    """pomdp-py's RockSample (its pure-Python module, or its Cython build) with the same
    layout and start; rocks uniform. The Cython build's sensor half-efficiency distance is
    fixed at 20 cells, the value ``model`` has."""
    import pomdp_py

    if cython:
        from pomdp_py.problems.rocksample.cythonize import rocksample_problem as rs
    else:
        from pomdp_py.problems.rocksample import rocksample_problem as rs
    state = rs.RSState if cython else rs.State
    rocks = {cell: i for i, cell in enumerate(model.rocks)}
    states = [
        state(model.start, tuple(rs.RockType.random() for _ in rocks), False)
        for _ in range(PARTICLES)
    ]
    start = state(model.start, tuple(rs.RockType.random() for _ in rocks), False)
    return rs.RockSampleProblem(model.n, model.k, start, rocks, pomdp_py.Particles(states))


def _python311_tag(agent: Any, grid: Any) -> Any:
    """pomdp-py's Tag rollout policy (uniform over the valid actions) and opponent motion with
    their draws from lists: pomdp-py's own call ``random.sample`` on sets, which Python 3.11
    refuses. The models are otherwise pomdp-py's. Returns the rollout policy."""
    from pomdp_py.problems.tag.models.components.motion_policy import TagTargetMotionPolicy
    from pomdp_py.problems.tag.models.policy_model import TagPolicyModel
    from pomdp_py.problems.tag.models.transition_model import TagTransitionModel

    def pick(options: Any) -> Any:
        return random.choice(sorted(options, key=str))

    class ListTagPolicy(TagPolicyModel):
        def rollout(self, state: Any, history: Any = None) -> Any:
            return pick(self.get_all_actions(state=state))

        def sample(self, state: Any, **kwargs: Any) -> Any:
            return self.rollout(state)

    class ListMotionPolicy(TagTargetMotionPolicy):
        def random(self, robot: Any, target: Any, valid: Any, mpe: bool = False) -> Any:
            if mpe or random.uniform(0, 1) > self._pr_stay:
                candidates = self._compute_candidate_actions(robot, target, valid)
                if candidates:
                    return TagTransitionModel.if_move_by(self._grid_map, target, pick(candidates))
            return target

    agent.transition_model.target_motion_policy = ListMotionPolicy(grid, pr_stay=0.2)
    return ListTagPolicy(grid_map=grid)


def rocksample_rates(s: BenchSettings) -> dict[str, float]:
    """Simulations/s on RockSample(7, 8) at the start belief: ``numba`` (sapomdp's generator
    model), ``pomdp_py`` (pomdp-py's pure-Python RockSample), ``pomdp_py_cython`` (its Cython
    build of the same model and ``sims_per_decision_100ms`` (numba)."""
    random.seed(0)
    model = rocksample(7, 8)
    out = _numba_rates(model, model.initial_belief(), s)
    for key, cython in (("pomdp_py", False), ("pomdp_py_cython", True)):
        problem = _pomdp_py_rocksample(model, cython)
        out[key] = _pomdp_py_rate(problem.agent, problem.agent.policy_model, s)
    return out


def tag_rates(s: BenchSettings) -> dict[str, float]:
    """Simulations/s on Tag at the start belief (robot at cell 0, opponent anywhere):
    ``numba``, ``pomdp_py``, and ``sims_per_decision_100ms`` (numba)."""
    import pomdp_py
    from pomdp_py.problems.tag.agent.agent import TagAgent
    from pomdp_py.problems.tag.domain.state import TagState
    from pomdp_py.problems.tag.example_worlds import world0
    from pomdp_py.problems.tag.models.components.grid_map import GridMap

    random.seed(0)
    model = tag()
    robot = 0  # the robot's cell; the opponent is uniform over the 29 cells (not tagged)
    probs = np.zeros(N_STATES)
    probs[robot * (N_CELLS + 1) : robot * (N_CELLS + 1) + N_CELLS] = 1.0 / N_CELLS
    out = _numba_rates(model, CategoricalBelief.from_probs(probs), s)
    grid = GridMap.from_str(world0[0])
    cells = sorted(grid.free_cells())
    start = cells[0]
    particles = [TagState(start, random.choice(cells), False) for _ in range(PARTICLES)]
    agent = TagAgent(pomdp_py.Particles(particles), grid, pr_stay=0.2, small=1, big=10)
    out["pomdp_py"] = _pomdp_py_rate(agent, _python311_tag(agent, grid), s)
    return out
