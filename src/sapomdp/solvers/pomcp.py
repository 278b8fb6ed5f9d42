"""POMCP (Silver & Veness 2010) planning from a samplable root belief.

Every decision builds a fresh tree from the exact root belief (root states are drawn from it, so
there is no particle deprivation: the belief is never represented by particles). The tree lives
in flat arrays indexed by node id (after BasicPOMCP.jl): per node and action a visit count and a
value; children are looked up by ``(node, action, observation)``.

Two backends share this configuration (:class:`SearchBackend`): the pure-Python
:class:`POMCPPlanner` here, which is the reference, and the compiled
:class:`FastPOMCPPlanner` (:mod:`sapomdp.solvers.pomcp_numba`) for models with an array form
(:mod:`sapomdp.compiled`). With ``random_stream = per_decision`` (the default) both
draw a 32-bit seed from the planner's generator at every decision and consume the same uniform
stream (:mod:`sapomdp.solvers.random_stream`), so for the same seed and a simulation budget they
choose the same actions from the same trees.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Generic, Protocol, cast, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from sapomdp.compiled.model import CompiledModel
from sapomdp.core.policy import NoDecision
from sapomdp.core.pomdp import GenerativePOMDP, HasRolloutPolicy, SamplableBelief, StateT
from sapomdp.solvers.compiled_model import compile_model
from sapomdp.solvers.random_stream import UniformStream, decision_seed, inverse_cdf


class RolloutPolicy(StrEnum):
    RANDOM = "random"  #: uniformly random actions
    MODEL = "model"  #: the model's ``rollout_action`` (e.g. greedy toward the sampled goal)


class SearchBackend(StrEnum):
    PYTHON = "python"  #: the reference search in this module; any GenerativePOMDP
    NUMBA = "numba"  #: compiled search; models with a compiled form (``compile_model``)


class RandomStream(StrEnum):
    """Where the Python backend's random draws come from."""

    #: a :class:`~sapomdp.solvers.random_stream.UniformStream` seeded per decision from the
    #: planner's generator — the numba backend's stream, so both backends agree
    PER_DECISION = "per_decision"
    #: straight from the planner's ``numpy.random.Generator`` (Python backend only)
    GENERATOR = "generator"


#: A root belief's exact action values, (n_actions,), NaN where the model has none.
RootValues = Callable[[Any], NDArray[np.float64]]


@runtime_checkable
class HasExactRootValues(Protocol):
    """A model that knows some root actions' values exactly, without simulating them."""

    def exact_root_values(self, belief: Any) -> NDArray[np.float64]:
        """(n_actions,) the exact expected discounted return of each action at the root
        belief where the model knows it (e.g. an action that ends the episode with a reward
        that depends only on the hidden state), NaN for the others."""
        ...


@dataclass(frozen=True)
class POMCPSolver:
    """POMCP configuration. Every default is listed here.

    Attributes:
        max_simulations: simulations per decision (stops at this or ``max_time_s``).
        max_time_s: wall-clock budget per decision, s; ``None`` = simulations only.
        max_depth: search depth limit in steps (Table I: 100).
        horizon_epsilon: also stop descending once ``γ^depth < horizon_epsilon``
            (Silver & Veness' ε-horizon; 0 disables it).
        exploration_constant: UCB1 constant ``c`` in ``Q + c·sqrt(ln N / N_a)``.
        rollout: how leaves are valued.
        seed: seeds the planner's own generator.
        backend: the reference Python search or the compiled one.
        random_stream: the Python backend's source of randomness (the numba backend always
            uses ``per_decision``).
        exact_root_values: decide with the model's exact value of a root action where it has
            one (:class:`HasExactRootValues`, e.g. a terminal grasp whose reward depends only
            on the hidden goal) instead of that action's sampled mean; the search itself is
            unchanged.
    """

    max_simulations: int = 1000
    max_time_s: float | None = None
    max_depth: int = 100
    horizon_epsilon: float = 1e-3
    exploration_constant: float = 1.0
    rollout: RolloutPolicy = RolloutPolicy.MODEL
    seed: int = 0
    backend: SearchBackend = SearchBackend.PYTHON
    random_stream: RandomStream = RandomStream.PER_DECISION
    exact_root_values: bool = False

    def __post_init__(self) -> None:
        if self.max_simulations < 1:
            raise ValueError(f"max_simulations must be >= 1, got {self.max_simulations}")
        if self.max_time_s is not None and not self.max_time_s > 0:
            raise ValueError(f"max_time_s must be > 0 s or None, got {self.max_time_s}")
        if self.max_depth < 1:
            raise ValueError(f"max_depth must be >= 1, got {self.max_depth}")
        if self.exploration_constant < 0:
            raise ValueError(f"exploration_constant must be >= 0, got {self.exploration_constant}")
        if self.backend is SearchBackend.NUMBA and self.random_stream is RandomStream.GENERATOR:
            raise ValueError("the numba backend draws from a per-decision stream only")

    def root_values(self, model: object) -> RootValues | None:
        """The model's exact root values if asked for (``exact_root_values``) and it has them."""
        if self.exact_root_values and isinstance(model, HasExactRootValues):
            return model.exact_root_values
        return None

    def solve(self, model: GenerativePOMDP[Any]) -> POMCPPlanner[Any] | FastPOMCPPlanner:
        """A planner for ``model``; the numba backend needs a compiled form (``TypeError``)."""
        rng = np.random.default_rng(self.seed)
        exact = self.root_values(model)
        if self.backend is SearchBackend.NUMBA:
            return FastPOMCPPlanner(self, compile_model(model), rng, exact)
        return POMCPPlanner(self, model, rng, exact)

    def effective_depth(self, discount: float) -> int:
        """``min(max_depth, ceil(log ε / log γ))``."""
        if self.horizon_epsilon <= 0 or discount >= 1:
            return self.max_depth
        return min(self.max_depth, math.ceil(math.log(self.horizon_epsilon) / math.log(discount)))


@dataclass
class SearchTree:
    """Flat arrays of a POMCP tree: node ``n``, action ``a``, children by (n, a, o)."""

    n_actions: int
    capacity: int = 1024
    node_visits: NDArray[np.int64] = field(init=False)
    action_visits: NDArray[np.int64] = field(init=False)
    action_values: NDArray[np.float64] = field(init=False)
    children: dict[tuple[int, int, int], int] = field(init=False)
    size: int = field(init=False)

    def __post_init__(self) -> None:
        self.node_visits = np.zeros(self.capacity, dtype=np.int64)
        self.action_visits = np.zeros((self.capacity, self.n_actions), dtype=np.int64)
        self.action_values = np.zeros((self.capacity, self.n_actions), dtype=np.float64)
        self.children = {}
        self.size = 1  # the root is node 0

    def add_node(self) -> int:
        if self.size == self.capacity:
            self.capacity *= 2
            self.node_visits = np.resize(self.node_visits, self.capacity)
            self.node_visits[self.size :] = 0
            for name in ("action_visits", "action_values"):
                old = getattr(self, name)
                new = np.zeros((self.capacity, self.n_actions), dtype=old.dtype)
                new[: self.size] = old[: self.size]
                setattr(self, name, new)
        node = self.size
        self.size += 1
        return node


@dataclass(frozen=True)
class TreeView:
    """A read-only copy of a POMCP tree after a decision (:meth:`POMCPPlanner.last_tree`,
    :meth:`FastPOMCPPlanner.last_tree`): node ``n`` (0 = root), action ``a``, observation
    ``o``. Every array is a copy marked read-only; the planner's own tree is not touched.

    Attributes:
        node_visits: (nodes,) simulations that passed through each node.
        action_visits: (nodes, actions) simulations that took ``a`` at ``n``.
        action_values: (nodes, actions) mean discounted return of ``a`` at ``n``.
        edges: (edges, 4) rows ``(node, action, observation, child)``.
        exploration_constant: the UCB1 ``c`` the search used.
    """

    node_visits: NDArray[np.int64]
    action_visits: NDArray[np.int64]
    action_values: NDArray[np.float64]
    edges: NDArray[np.int64]
    exploration_constant: float


def _read_only(array: NDArray[Any]) -> NDArray[Any]:
    out = np.array(array, copy=True)
    out.flags.writeable = False
    return out


class POMCPPlanner(Generic[StateT]):
    """The policy returned by :meth:`POMCPSolver.solve`: plans afresh at every call."""

    def __init__(
        self,
        solver: POMCPSolver,
        model: GenerativePOMDP[StateT],
        rng: np.random.Generator,
        root_values: RootValues | None = None,
    ) -> None:
        self.solver = solver
        self.model = model
        self.rng = rng
        #: the model's exact root values the decision uses (``None``: the sampled means only)
        self.root_values = root_values
        self._depth = solver.effective_depth(model.discount)
        uses_model = solver.rollout is RolloutPolicy.MODEL
        if uses_model and not isinstance(model, HasRolloutPolicy):
            raise ValueError(
                f"{type(model).__name__} has no rollout_action(); use rollout='random'"
            )
        self._rollout_action = model.rollout_action if uses_model else None  # type: ignore[attr-defined]
        self._stream = rng
        self._last_tree: SearchTree | None = None

    def for_model(self, model: GenerativePOMDP[StateT]) -> POMCPPlanner[StateT]:
        """The same search (settings and random generator) in ``model``, e.g. one whose goal
        points moved: every decision builds its tree afresh from the model it is given, and
        the exact root values (if used) are ``model``'s."""
        return POMCPPlanner(self.solver, model, self.rng, self.solver.root_values(model))

    def action(self, belief: SamplableBelief[StateT]) -> int:
        return self.action_info(belief)[0]

    def action_info(self, belief: SamplableBelief[StateT]) -> tuple[int, dict[str, Any]]:
        tree = SearchTree(self.model.n_actions)
        start = time.perf_counter()
        if self.solver.random_stream is RandomStream.PER_DECISION:
            # UniformStream implements the Generator calls models make (random, integers(n),
            # choice(n, p)) from one uniform each; see sapomdp.solvers.random_stream.
            self._stream = cast(np.random.Generator, UniformStream(decision_seed(self.rng)))
        else:
            self._stream = self.rng
        deadline = None if self.solver.max_time_s is None else start + self.solver.max_time_s
        n_sims = 0
        while n_sims < self.solver.max_simulations:
            state = belief.sample(self._stream)
            if not self.model.is_terminal(state):
                self._simulate(tree, state, 0, 0)
            n_sims += 1
            if deadline is not None and time.perf_counter() >= deadline:
                break
        elapsed = time.perf_counter() - start
        self._last_tree = tree
        exact = None if self.root_values is None else self.root_values(belief)
        return _decide(
            tree.action_values[0], tree.action_visits[0], n_sims, tree.size, elapsed, exact
        )

    def last_tree(self) -> TreeView:
        """A read-only copy of the latest decision's tree.

        Raises:
            RuntimeError: no decision was made yet.
        """
        tree = self._last_tree
        if tree is None:
            raise RuntimeError("the planner has made no decision yet")
        n = tree.size
        edges = [(*key, child) for key, child in tree.children.items()]
        return TreeView(
            node_visits=_read_only(tree.node_visits[:n]),
            action_visits=_read_only(tree.action_visits[:n]),
            action_values=_read_only(tree.action_values[:n]),
            edges=_read_only(np.array(sorted(edges), dtype=np.int64).reshape(-1, 4)),
            exploration_constant=self.solver.exploration_constant,
        )

    def _ucb_action(self, tree: SearchTree, node: int) -> int:
        visits = tree.action_visits[node]
        untried = np.flatnonzero(visits == 0)
        if untried.size:
            return int(untried[self._stream.integers(untried.size)])
        log_n = math.log(tree.node_visits[node])
        scores = tree.action_values[node] + self.solver.exploration_constant * np.sqrt(
            log_n / visits
        )
        return int(np.argmax(scores))

    def _simulate(self, tree: SearchTree, state: StateT, node: int, depth: int) -> float:
        if depth >= self._depth:
            return 0.0
        action = self._ucb_action(tree, node)
        next_state, obs, reward, terminal = self.model.step(state, action, self._stream)
        key = (node, action, obs)
        child = tree.children.get(key)
        future = 0.0
        if not terminal:
            if child is None:
                tree.children[key] = tree.add_node()
                future = self._rollout(next_state, depth + 1)
            else:
                future = self._simulate(tree, next_state, child, depth + 1)
        elif child is None:
            tree.children[key] = tree.add_node()
        total = reward + self.model.discount * future
        tree.node_visits[node] += 1
        tree.action_visits[node, action] += 1
        n = tree.action_visits[node, action]
        tree.action_values[node, action] += (total - tree.action_values[node, action]) / n
        return total

    def _rollout(self, state: StateT, depth: int) -> float:
        total, discount = 0.0, 1.0
        gamma = self.model.discount
        while depth < self._depth:
            if self._rollout_action is not None:
                action = self._rollout_action(state, self._stream)
            else:
                action = int(self._stream.integers(self.model.n_actions))
            state, _, reward, terminal = self.model.step(state, action, self._stream)
            total += discount * reward
            if terminal:
                break
            discount *= gamma
            depth += 1
        return total


def _decide(
    values: NDArray[np.float64],
    visits: NDArray[np.int64],
    simulations: int,
    tree_nodes: int,
    planning_s: float,
    exact: NDArray[np.float64] | None = None,
) -> tuple[int, dict[str, Any]]:
    """The root action with the best value among those tried — the sampled mean, or the
    model's exact value where ``exact`` has one (finite), tried or not — and the planner info
    (``q_values``: the values decided on; ``sampled_q_values`` too when ``exact`` is given)."""
    if visits.sum() == 0:
        raise NoDecision(
            "POMCP ran no simulation from a non-terminal state: every sampled root state was "
            "terminal, or the budget is too small; raise max_simulations or max_time_s"
        )
    decided = values
    known = np.zeros(values.shape, dtype=bool)
    if exact is not None:
        known = np.isfinite(exact)
        decided = np.where(known, exact, values)
    masked = np.where((visits > 0) | known, decided, -np.inf)
    info: dict[str, Any] = {
        "q_values": decided.tolist(),
        "visits": visits.tolist(),
        "simulations": simulations,
        "tree_nodes": tree_nodes,
        "planning_s": planning_s,
    }
    if exact is not None:
        info["sampled_q_values"] = values.tolist()
    return int(np.argmax(masked)), info


@runtime_checkable
class CategoricalRoot(Protocol):
    """What the compiled planner reads from a belief: probabilities over the hidden index
    (goal, tiger side) — ``GoalBelief`` and ``CategoricalBelief`` both have them."""

    @property
    def probs(self) -> NDArray[np.float64]: ...


@runtime_checkable
class HasHiddenProbs(Protocol):
    """A belief whose hidden index is more than its ``probs`` describe (``GoalBelief`` under
    adaptive silence: the goal and the operator's kind); read instead of ``probs``."""

    @property
    def hidden_probs(self) -> NDArray[np.float64]: ...


@runtime_checkable
class HasPosition(Protocol):
    """A belief with a known end-effector position ``ee`` (3,), m (``GoalBelief``)."""

    @property
    def ee(self) -> NDArray[np.float64]: ...


@runtime_checkable
class HasKnownState(Protocol):
    """A belief whose observed state part is a vector in the compiled model's layout
    (``GoalBelief``: the position, then the history under reactive silence)."""

    @property
    def known_state(self) -> NDArray[np.float64]: ...


class FastPOMCPPlanner:
    """The compiled POMCP policy returned by :meth:`POMCPSolver.solve` with
    ``backend = numba``. Plans afresh at every call in reused tree arrays.

    The root belief is read as exact probabilities over the hidden index
    (``belief.hidden_probs`` if it has them, else ``belief.probs``)
    plus the known state part: ``belief.known_state`` (the compiled model's layout, e.g. the
    position and its history under reactive silence), else ``belief.ee``, else zeros.
    """

    def __init__(
        self,
        solver: POMCPSolver,
        model: CompiledModel,
        rng: np.random.Generator,
        root_values: RootValues | None = None,
    ) -> None:
        from sapomdp.solvers import pomcp_numba

        if solver.rollout is RolloutPolicy.MODEL and not model.has_rollout_policy:
            raise ValueError(
                f"the compiled {model.name} model has no rollout policy; use rollout='random'"
            )
        self.solver = solver
        self.model = model
        self.rng = rng
        #: the source model's exact root values the decision uses (``None``: sampled only)
        self.root_values = root_values
        self._kernel = pomcp_numba
        self._depth = solver.effective_depth(model.discount)
        initial = min(solver.max_simulations + 1, 1 << 16)
        self._tree = pomcp_numba.ArrayTree(model.n_actions, model.n_observations, initial)
        #: s to compile the kernels (first run on a machine) or load them from numba's cache,
        #: paid here so that the first decision is as fast as the rest
        self.warm_up_s = pomcp_numba.warm_up(model)
        self._decided = False

    def for_model(self, model: object) -> FastPOMCPPlanner:
        """The same compiled search (settings, random generator and tree arrays) in ``model``
        (a model with a compiled form, e.g. a SAPOMDP whose goal points moved), compiled
        afresh: its arrays are passed to the kernel at every search, so nothing of the old
        model's goals remains, and the exact root values (if used) are ``model``'s. The
        kernel of the model's data class is already compiled."""
        compiled = compile_model(model)
        planner = copy.copy(self)
        planner.model = compiled
        planner.root_values = self.solver.root_values(model)
        planner._depth = self.solver.effective_depth(compiled.discount)
        if (compiled.n_actions, compiled.n_observations) != (
            self.model.n_actions,
            self.model.n_observations,
        ):
            initial = min(self.solver.max_simulations + 1, 1 << 16)
            planner._tree = self._kernel.ArrayTree(
                compiled.n_actions, compiled.n_observations, initial
            )
        planner._decided = False
        return planner

    def action(self, belief: CategoricalRoot) -> int:
        return self.action_info(belief)[0]

    def action_info(self, belief: CategoricalRoot) -> tuple[int, dict[str, Any]]:
        if isinstance(belief, HasKnownState):
            ee = belief.known_state
        elif isinstance(belief, HasPosition):
            ee = belief.ee
        else:
            ee = np.zeros(self.model.state_size)
        probs = belief.hidden_probs if isinstance(belief, HasHiddenProbs) else belief.probs
        result = self._kernel.search(
            self.model,
            self._tree,
            decision_seed(self.rng),
            inverse_cdf(probs),
            ee,
            max_simulations=self.solver.max_simulations,
            max_time_s=self.solver.max_time_s,
            max_depth=self._depth,
            exploration_constant=self.solver.exploration_constant,
            greedy_rollout=self.solver.rollout is RolloutPolicy.MODEL,
        )
        tree = self._tree
        self._decided = True
        return _decide(
            tree.action_values[0].copy(),
            tree.action_visits[0].copy(),
            result.simulations,
            result.tree_nodes,
            result.planning_s,
            None if self.root_values is None else self.root_values(belief),
        )

    def last_tree(self) -> TreeView:
        """A read-only copy of the latest decision's tree (the reused arrays stay as they are).

        Raises:
            RuntimeError: no decision was made yet.
        """
        if not self._decided:
            raise RuntimeError("the planner has made no decision yet")
        tree, n = self._tree, self._tree.size
        children = tree.children[:n]
        node, action, obs = np.nonzero(children >= 0)
        edges = np.stack([node, action, obs, children[node, action, obs]], axis=1)
        return TreeView(
            node_visits=_read_only(tree.node_visits[:n]),
            action_visits=_read_only(tree.action_visits[:n]),
            action_values=_read_only(tree.action_values[:n]),
            edges=_read_only(edges.astype(np.int64).reshape(-1, 4)),
            exploration_constant=self.solver.exploration_constant,
        )
