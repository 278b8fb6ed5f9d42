"""DESPOT online planning (Somani et al. 2013; Ye et al. 2017) for tabular models, compiled
(:mod:`sapomdp.solvers.despot_numba`).

At every decision the planner draws ``scenarios`` start states from the exact belief and, for
each, the uniforms that fix its successors and observations to ``max_depth``, then runs DESPOT
trials for ``max_time_s`` seconds (or ``max_trials``) and takes the root action with the best
lower bound. Bounds: the MDP value (upper) and the best blind policy (lower) of the scenarios'
states, with ``default_policy = mode_mdp`` also the return of the MDP-greedy action of the
scenarios' most frequent state, step by step (the DESPOT library's default for Tag). No
regularisation (λ = 0); ``xi`` is the target gap fraction ξ of the weighted excess
uncertainty. Every random choice comes from the planner's generator, seeded by ``seed``.

The tree lives in flat arrays (:class:`DESPOTTree`) kept across decisions; its pools double
when an expansion finds no room, up to ``max_tree_mb`` (a 0.1 s decision on RockSample(7, 8)
with 500 scenarios holds ≈ 4 million scenario-states, 90 MB; 1 s ≈ 10× that).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sapomdp.core.belief import CategoricalBelief
from sapomdp.core.policy import NoDecision
from sapomdp.core.sparse import SparseTabularPOMDP, TabularModel
from sapomdp.core.tabular import TabularPOMDP
from sapomdp.solvers.bounds import blind_lower_bound, mdp_q_values
from sapomdp.solvers.mdp_rollout import HasSparseForm
from sapomdp.solvers.planning_clock import PlanningClock
from sapomdp.solvers.random_stream import inverse_cdf
from sapomdp.solvers.tabular_compiled import tabular_data

#: (node, action) entries the planner starts with (the node pool is this over the actions).
Q_CAPACITY = 2**20
#: Scenario-state entries the particle pool starts with.
PARTICLE_CAPACITY = 2**22
#: Trials per compiled call between two looks at the clock.
TRIALS_PER_CALL = 8
#: Value iteration's stopping tolerance for the MDP upper bound, reward units.
MDP_TOLERANCE = 1e-6


class DefaultPolicy(StrEnum):
    """The policy whose value on a new node's scenarios is its lower bound."""

    #: the best "always do ``a``" over the node's scenarios (exact per-state values)
    BLIND = "blind"
    #: that, or if larger the return of acting, step by step, on the MDP-greedy action of the
    #: scenarios' most frequent non-terminal state (the DESPOT library's ``MODE-MDP``, its
    #: default lower bound for Tag); costs a simulation of every new node's scenarios to the
    #: depth limit
    MODE_MDP = "mode_mdp"


@dataclass(frozen=True)
class DESPOTSolver:
    """DESPOT configuration. Every default is listed here.

    Attributes:
        scenarios: K, sampled scenarios per decision (DESPOT's default 500).
        max_depth: search depth D, steps (DESPOT's default 90).
        max_time_s: wall-clock budget per decision, s; ``None`` = trials only.
        max_trials: trials per decision.
        xi: ξ in (0, 1], the fraction of the root gap a node's gap must exceed to be explored.
        default_policy: what a new node's lower bound comes from (:class:`DefaultPolicy`).
        clock: what ``max_time_s`` counts (:class:`PlanningClock`).
        max_tree_mb: memory the tree may grow to, MB (its pools double when full; a search
            that would need more stops there and reports ``tree_full``).
        seed: seeds the planner's generator.
    """

    scenarios: int = 500
    max_depth: int = 90
    max_time_s: float | None = 1.0
    max_trials: int = 10**9
    xi: float = 0.95
    default_policy: DefaultPolicy = DefaultPolicy.BLIND
    clock: PlanningClock = PlanningClock.WALL
    max_tree_mb: float = 2000.0
    seed: int = 0

    def __post_init__(self) -> None:
        if not 1 <= self.scenarios <= 100_000:
            raise ValueError(f"scenarios must be in 1..100000, got {self.scenarios}")
        if self.max_depth < 1:
            raise ValueError(f"max_depth must be >= 1, got {self.max_depth}")
        if self.max_time_s is not None and not self.max_time_s > 0:
            raise ValueError(f"max_time_s must be > 0 s or None, got {self.max_time_s}")
        if self.max_trials < 1:
            raise ValueError(f"max_trials must be >= 1, got {self.max_trials}")
        if not 0 < self.xi <= 1:
            raise ValueError(f"xi must be in (0, 1], got {self.xi}")
        if not self.max_tree_mb >= 1:
            raise ValueError(f"max_tree_mb must be >= 1 MB, got {self.max_tree_mb}")

    def solve(self, model: Any) -> DESPOTPlanner:
        """A planner for a tabular model (or one with ``to_sparse()``, such as RockSample)."""
        tables: TabularModel
        if isinstance(model, TabularPOMDP | SparseTabularPOMDP):
            tables = model
        elif isinstance(model, HasSparseForm):
            tables = model.to_sparse()
        else:
            raise TypeError(f"DESPOT needs a tabular model, not {type(model).__name__}")
        if not tables.discount < 1:
            raise ValueError("DESPOT's bounds need a discount below 1")
        return DESPOTPlanner(self, tables, np.random.default_rng(self.seed))


class DESPOTPlanner:
    """The policy :meth:`DESPOTSolver.solve` returns: plans afresh at every call."""

    def __init__(self, solver: DESPOTSolver, model: TabularModel, rng: np.random.Generator):
        from sapomdp.solvers import despot_numba

        self.solver = solver
        self.model = model
        self.rng = rng
        self._kernel = despot_numba
        data = tabular_data(model)
        self._ints = np.asarray(data.ints, np.int64)
        self._floats = np.asarray(data.floats, np.float64)
        self._blind = np.ascontiguousarray(blind_lower_bound(model).T)  # (S, A)
        q_mdp = mdp_q_values(model, MDP_TOLERANCE, 10_000)
        self._v_upper = np.ascontiguousarray(q_mdp.max(axis=0))
        mode_mdp = solver.default_policy is DefaultPolicy.MODE_MDP
        self._policy = np.argmax(q_mdp, axis=0) if mode_mdp else np.zeros(0, np.int64)
        self._tally = np.zeros(model.n_states, np.int64)
        # The upper bound is exact only to VI's error ε·γ/(1−γ): a root gap below that (e.g. in
        # an absorbing state, which a .pomdp file cannot mark terminal) is closed.
        gamma = float(model.discount)
        self._gap_tolerance = 2 * MDP_TOLERANCE * gamma / (1 - gamma)
        self._tree = DESPOTTree(model.n_actions, solver.scenarios)
        self._last: tuple[NDArray[np.float64], NDArray[np.int64]] | None = None
        self.warm_up_s = self._warm_up()
        self._last = None  # the warm-up's tree is no decision

    def _warm_up(self) -> float:
        """Compile (or load) the kernel with a tiny search; returns the seconds it took."""
        start = time.perf_counter()
        belief = self.model.initial_belief()
        self._search(belief, 2, np.random.default_rng(0), None)
        return time.perf_counter() - start

    def action(self, belief: CategoricalBelief) -> int:
        return self.action_info(belief)[0]

    def action_info(self, belief: CategoricalBelief) -> tuple[int, dict[str, Any]]:
        start = time.perf_counter()
        trials, nodes, full = self._search(belief, self.solver.max_trials, self.rng,
                                           self.solver.max_time_s)  # fmt: skip
        n_a, tree = self.model.n_actions, self._tree
        if tree.node["expanded"][0]:
            q_lower = tree.q["lower"][:n_a].copy()
            q_upper = tree.q["upper"][:n_a].copy()
        else:  # not even the root was expanded: act on the blind bound
            q_lower = self._blind[tree.p_state[: self.solver.scenarios]].mean(axis=0)
            q_upper = np.full(n_a, tree.node["upper"][0])  # U(b) bounds every Q(b, a)
        action = int(np.argmax(q_lower))
        info = {
            "q_lower": q_lower.tolist(),
            "q_upper": q_upper.tolist(),
            "lower": float(tree.node["lower"][0]),
            "upper": float(tree.node["upper"][0]),
            "trials": trials,
            "tree_nodes": nodes,
            "tree_mb": tree.nbytes() / 1e6,
            "tree_full": full,
            "planning_s": time.perf_counter() - start,
        }
        return action, info

    def _search(
        self,
        belief: CategoricalBelief,
        max_trials: int,
        rng: np.random.Generator,
        max_time_s: float | None,
    ) -> tuple[int, int, bool]:
        """Plant the root and run trials; returns (trials, tree nodes, whether the tree hit
        ``max_tree_mb``)."""
        s, k = self.solver, self.solver.scenarios
        clock = s.clock.reader()
        start = clock()
        probs = belief.probs
        if probs.shape != (self.model.n_states,):
            raise ValueError(
                f"belief over {probs.size} states for a {self.model.n_states}-state model"
            )
        if np.all(self.model.terminal[probs > 0]):
            raise NoDecision("every state of the belief is terminal")
        states = np.searchsorted(inverse_cdf(probs), rng.random(k), side="right")
        streams = rng.random((k, s.max_depth, 2))
        tree = self._tree
        node = tree.node
        node["first"][0], node["count"][0], node["depth"][0] = 0, k, 0
        node["parent"][0], node["expanded"][0] = -1, 0
        tree.p_scenario[:k] = np.arange(k)
        tree.p_state[:k] = states
        self._kernel._init_bounds(
            0, 1.0, 1.0 / k, tree.p_state, node["first"], node["count"], self._blind,
            self._v_upper, node["lower"], node["upper"], np.zeros(self.model.n_actions),
            self._ints, self._floats, float(self.model.discount), streams, self._policy, 0,
            tree.p_scenario, tree.next_state, self._tally,
        )  # fmt: skip
        sizes = np.array([1, k, 0], np.int64)
        deadline = None if max_time_s is None else start + max_time_s
        done, full = 0, False
        while done < max_trials:
            batch = min(TRIALS_PER_CALL, max_trials - done)
            node, q = tree.node, tree.q  # grow() replaces the arrays
            ran, status = self._kernel.despot_trials(
                self._ints, self._floats, float(self.model.discount), streams, self._blind,
                self._v_upper, self._policy, float(s.xi), self._gap_tolerance, int(s.max_depth),
                int(batch), sizes, tree.p_scenario, tree.p_state, node["first"], node["count"],
                node["depth"], node["parent"], node["expanded"], node["lower"], node["upper"],
                q["reward"], q["lower"], q["upper"], q["first"], q["count"], q["children"],
                tree.next_state, tree.next_obs, self._tally,
            )  # fmt: skip
            done += ran
            gap_closed = status == self._kernel.RAN and ran < batch
            if gap_closed or _past(deadline, clock):
                break
            if status != self._kernel.RAN:
                full = not tree.grow(status == self._kernel.PARTICLES_FULL, s.max_tree_mb)
                if full or _past(deadline, clock):
                    break
        self._last = (streams, sizes)
        return done, int(sizes[0]), full

    def last_tree(self) -> DESPOTTreeView:
        """A read-only copy of the latest decision's tree (the reused pools stay as they are).

        Raises:
            RuntimeError: no decision was made yet.
        """
        if self._last is None:
            raise RuntimeError("the planner has made no decision yet")
        streams, sizes = self._last
        tree, n_a = self._tree, self.model.n_actions
        nodes, particles, slots = (int(x) for x in sizes)
        return DESPOTTreeView(
            node={name: _read_only(a[:nodes]) for name, a in tree.node.items()},
            q={
                name: _read_only(a[: nodes * n_a])
                for name, a in tree.q.items()
                if name != "children"
            },
            q_children=_read_only(tree.q["children"][:slots]),
            p_scenario=_read_only(tree.p_scenario[:particles]),
            p_state=_read_only(tree.p_state[:particles]),
            streams=_read_only(streams),
            n_actions=n_a,
        )


@dataclass(frozen=True)
class DESPOTTreeView:
    """A read-only copy of a DESPOT tree after a decision (:meth:`DESPOTPlanner.last_tree`).

    Attributes:
        node: per-node arrays (``first``, ``count`` particles, ``depth``, ``parent`` (the
            (node, action) slot ``parent_node·A + a``, −1 at the root), ``expanded``, ``lower``
            and ``upper`` bound).
        q: per-(node, action) arrays, slot ``node·A + a`` (``reward``, ``lower``, ``upper``,
            ``first`` child slot, ``count`` of children).
        q_children: child node ids, by child slot.
        p_scenario, p_state: each particle's scenario and state (a node's particles are
            ``first … first + count``).
        streams: (scenarios, depth, 2) the uniforms that fix each scenario's successors and
            observations.
        n_actions: actions of the model.
    """

    node: dict[str, NDArray[Any]]
    q: dict[str, NDArray[Any]]
    q_children: NDArray[np.int64]
    p_scenario: NDArray[np.int32]
    p_state: NDArray[np.int32]
    streams: NDArray[np.float64]
    n_actions: int


def _read_only(array: NDArray[Any]) -> NDArray[Any]:
    out = np.array(array, copy=True)
    out.flags.writeable = False
    return out


#: The integer per-node and per-(node, action) arrays of :class:`DESPOTTree`.
_NODE_INTS = ("first", "count", "depth", "parent", "expanded")
_Q_INTS = ("first", "count", "children")


class DESPOTTree:
    """The DESPOT tree in flat arrays, reused across decisions: a particle pool (``p_scenario``,
    ``p_state``), per-node arrays (``node``: first particle, count, depth, parent, expanded,
    lower and upper bound) and per-(node, action) arrays (``q``: reward, bounds, first child
    slot, child count, children). Pools start small and double when full."""

    def __init__(self, n_actions: int, scenarios: int) -> None:
        self.p_scenario = np.zeros(max(PARTICLE_CAPACITY, 4 * n_actions * scenarios), np.int32)
        self.p_state = np.zeros_like(self.p_scenario)
        self.next_state = np.zeros(scenarios, np.int64)
        self.next_obs = np.zeros(scenarios, np.int64)
        nodes = Q_CAPACITY // n_actions
        qs = nodes * n_actions
        self.node: dict[str, NDArray[Any]] = {n: np.zeros(nodes, np.int64) for n in _NODE_INTS}
        self.node |= {name: np.zeros(nodes) for name in ("lower", "upper")}
        self.q: dict[str, NDArray[Any]] = {name: np.zeros(qs, np.int64) for name in _Q_INTS}
        self.q |= {name: np.zeros(qs) for name in ("reward", "lower", "upper")}

    def nbytes(self) -> int:
        """Bytes held by the tree's arrays."""
        return self._particle_bytes() + self._node_bytes()

    def _particle_bytes(self) -> int:
        return int(self.p_scenario.nbytes + self.p_state.nbytes)

    def _node_bytes(self) -> int:
        return sum(a.nbytes for a in (*self.node.values(), *self.q.values()))

    def grow(self, particles: bool, max_mb: float) -> bool:
        """Double the particle pool (``particles``) or the node pool, keeping the contents;
        ``False`` (and nothing changes) if the tree would pass ``max_mb`` MB."""
        extra = self._particle_bytes() if particles else self._node_bytes()
        if self.nbytes() + extra > max_mb * 1e6:
            return False
        if particles:
            self.p_scenario = _doubled(self.p_scenario)
            self.p_state = _doubled(self.p_state)
        else:
            self.node = {name: _doubled(a) for name, a in self.node.items()}
            self.q = {name: _doubled(a) for name, a in self.q.items()}
        return True


def _past(deadline: float | None, clock: Callable[[], float]) -> bool:
    """Whether ``deadline`` (``clock()`` seconds; ``None`` = none) has passed."""
    return deadline is not None and clock() >= deadline


def _doubled(a: NDArray[Any]) -> NDArray[Any]:
    """``a`` in an array twice its length; the new half is left unwritten (the kernel writes
    every entry before it reads it), so its pages cost nothing until used."""
    out = np.empty(2 * a.shape[0], a.dtype)
    out[: a.shape[0]] = a
    return out
