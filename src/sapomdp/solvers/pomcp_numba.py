"""Compiled POMCP search (numba ``@njit(cache=True)``), the fast backend of
:class:`~sapomdp.solvers.pomcp.POMCPSolver`, for any model with a compiled form.

The kernel is the reference search of :mod:`sapomdp.solvers.pomcp` written out iteratively: the
same UCB1 selection, expansion, greedy/random rollout and running-mean backup, on the same tree
layout (per node a visit count, per (node, action) a count and a mean value, children in a dense
``(node, action, observation)`` table, ``-1`` = none). It takes the model's generative step as a
parameter (:func:`search_tree`), resolved by the type of the model's data
(:mod:`sapomdp.compiled.dynamics`); :func:`search_entry` makes, once per model, the cached entry
point that binds the kernel to that model. The kernel and the steps draw from one explicit
MT19937 stream (:mod:`sapomdp.compiled.mt19937`, an array the search holds and passes to the
steps), the stream the Python models consume as a
:class:`~sapomdp.solvers.random_stream.UniformStream`, so with the same 32-bit seed both
backends build the same tree.

Compiled code is cached on disk (``cache=True``: next to each source file, or in
``NUMBA_CACHE_DIR`` / the user cache when that is not writable), so only the first run on a
machine pays the compile. A model's entry is recompiled when this file changes (numba checks
the entry's own file) or the model's dynamics do (their fingerprint is in the entry's cache key,
:func:`search_entry`); helpers a model's step calls from other files are not tracked: after
editing one, ``make clean-numba`` drops the cached entry points.
"""

from __future__ import annotations

import functools
import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit
from numba.core.errors import NumbaIRAssumptionWarning
from numpy.typing import NDArray

from sapomdp.compiled.dynamics import (
    dynamics_fingerprint,
    model_hidden_terminal,
    model_is_terminal,
    model_rollout_action,
    model_step,
)
from sapomdp.compiled.model import CompiledModel
from sapomdp.compiled.mt19937 import stream_state, uniform


@njit(cache=True, error_model="numpy")
def _choice(cdf: NDArray[np.float64], n: int, u: float) -> int:
    """``searchsorted(cdf[:n], u, side="right")`` by bisection (``cdf`` non-decreasing): the
    first index whose entry exceeds ``u``, or ``n``."""
    lo, hi = 0, n
    while lo < hi:
        mid = (lo + hi) >> 1
        if cdf[mid] <= u:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True, error_model="numpy", inline="always")
def _copy(src: NDArray[np.float64], dst: NDArray[np.float64]) -> None:
    """``dst[:] = src`` as a plain loop (a slice assignment costs more than a short state)."""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@njit(cache=True, error_model="numpy")
def _ucb(
    node: int,
    node_visits: NDArray[np.int64],
    action_visits: NDArray[np.int64],
    action_values: NDArray[np.float64],
    c: float,
    untried: NDArray[np.int64],
    rng: NDArray[np.uint32],
) -> int:
    n_actions = action_visits.shape[1]
    count = 0
    for a in range(n_actions):
        if action_visits[node, a] == 0:
            untried[count] = a
            count += 1
    if count > 0:
        return untried[int(uniform(rng) * count)]
    log_n = math.log(node_visits[node])
    best, best_score = 0, -math.inf
    for a in range(n_actions):
        score = action_values[node, a] + c * math.sqrt(log_n / action_visits[node, a])
        if score > best_score:
            best, best_score = a, score
    return best


@njit(error_model="numpy")
def search_tree(
    data: Any,
    scratch_size: int,
    discount: float,
    root_cdf: NDArray[np.float64],
    root_x: NDArray[np.float64],
    n_sims: int,
    max_depth: int,
    c: float,
    greedy: bool,
    node_visits: NDArray[np.int64],
    action_visits: NDArray[np.int64],
    action_values: NDArray[np.float64],
    children: NDArray[np.int32],
    size: int,
    rng: NDArray[np.uint32],
) -> tuple[int, int]:
    """Run up to ``n_sims`` simulations from the root (node 0); stop early when the tree has
    no room for another node. Returns ``(simulations run, tree size)``.

    The model is its ``data`` (a named tuple of arrays whose class has compiled dynamics,
    :func:`~sapomdp.compiled.dynamics.register_dynamics`); its step gets ``scratch_size`` floats
    of scratch and the random stream ``rng`` (:mod:`sapomdp.compiled.mt19937`, advanced in
    place: the next call continues it). Not cached itself: called through the model's cached
    entry point (:func:`search_entry`).
    """
    capacity, n_actions = action_visits.shape
    n_hidden = root_cdf.shape[0]
    n_x = root_x.shape[0]
    root_terminal = model_is_terminal(data, root_x)
    path_nodes = np.empty(max_depth, np.int64)
    path_actions = np.empty(max_depth, np.int64)
    path_rewards = np.empty(max_depth, np.float64)
    untried = np.empty(n_actions, np.int64)
    x = np.empty(n_x)
    x_next = np.empty(n_x)
    cur = np.empty(n_x)
    buf = np.empty(n_x)
    scratch = np.empty(scratch_size)
    done = 0
    while done < n_sims and size < capacity:
        hidden = _choice(root_cdf, n_hidden, uniform(rng))
        done += 1
        if root_terminal or model_hidden_terminal(data, hidden):
            continue
        _copy(root_x, x)
        node, depth, length = 0, 0, 0
        leaf = 0.0
        while depth < max_depth:
            action = _ucb(node, node_visits, action_visits, action_values, c, untried, rng)
            hidden, obs, reward, terminal = model_step(
                data, x, hidden, action, x_next, scratch, rng
            )
            path_nodes[length] = node
            path_actions[length] = action
            path_rewards[length] = reward
            length += 1
            child = children[node, action, obs]
            if terminal:
                if child < 0:
                    children[node, action, obs] = size
                    size += 1
                break
            if child < 0:
                children[node, action, obs] = size
                size += 1
                # rollout from (x_next, hidden) at depth + 1
                disc, rollout_depth = 1.0, depth + 1
                _copy(x_next, cur)
                while rollout_depth < max_depth:
                    if greedy:
                        rollout = model_rollout_action(data, cur, hidden, rng)
                    else:
                        rollout = int(uniform(rng) * n_actions)
                    hidden, _, reward, terminal = model_step(
                        data, cur, hidden, rollout, buf, scratch, rng
                    )
                    _copy(buf, cur)
                    leaf += disc * reward
                    if terminal:
                        break
                    disc *= discount
                    rollout_depth += 1
                break
            node = child
            _copy(x_next, x)
            depth += 1
        total = leaf
        for i in range(length - 1, -1, -1):
            total = path_rewards[i] + discount * total
            n, a = path_nodes[i], path_actions[i]
            node_visits[n] += 1
            action_visits[n, a] += 1
            action_values[n, a] += (total - action_values[n, a]) / action_visits[n, a]
    return done, size


@functools.cache
def search_entry(data_class: type) -> Callable[..., tuple[int, int]]:
    """The cached compiled entry point of :func:`search_tree` for models whose data is a
    ``data_class`` (same arguments, same result), made once per class.

    Each class gets its own entry (numba names the cache files after ``__qualname__``, so one
    model's cache index never names another model's types), and the entry's closure holds
    :func:`~sapomdp.compiled.dynamics.dynamics_fingerprint` (numba hashes a cached closure's
    variables into the cache key), so editing the model's dynamics compiles a new entry instead
    of loading a stale one. The kernel is called as this module's global, not passed in: a
    captured dispatcher would put a per-process id into the key, and the cache would never hit.

    Raises:
        TypeError: no compiled dynamics are registered for ``data_class``.
    """
    fingerprint = dynamics_fingerprint(data_class)

    def entry(*args: Any) -> tuple[int, int]:
        fingerprint  # noqa: B018  (read, so it is in the closure and so in the cache key)
        return search_tree(*args)

    entry.__qualname__ = f"search_tree.{data_class.__module__}.{data_class.__qualname__}"
    compiled: Callable[..., tuple[int, int]] = njit(cache=True, error_model="numpy")(entry)
    return compiled


@dataclass
class ArrayTree:
    """Preallocated POMCP tree arrays, reused across decisions and doubled when full.

    ``children[n, a, o]`` is the child node id of node ``n`` after action ``a`` and
    observation ``o``, or −1.
    """

    n_actions: int
    n_observations: int
    capacity: int = 1024
    size: int = 1
    node_visits: NDArray[np.int64] = field(init=False)
    action_visits: NDArray[np.int64] = field(init=False)
    action_values: NDArray[np.float64] = field(init=False)
    children: NDArray[np.int32] = field(init=False)

    def __post_init__(self) -> None:
        self.node_visits = np.zeros(self.capacity, np.int64)
        self.action_visits = np.zeros((self.capacity, self.n_actions), np.int64)
        self.action_values = np.zeros((self.capacity, self.n_actions), np.float64)
        self.children = np.full((self.capacity, self.n_actions, self.n_observations), -1, np.int32)

    def clear(self) -> None:
        """Back to a lone root; only the rows in use are reset."""
        used = self.size
        self.node_visits[:used] = 0
        self.action_visits[:used] = 0
        self.action_values[:used] = 0.0
        self.children[:used] = -1
        self.size = 1

    def reserve(self, capacity: int) -> None:
        """Grow (never shrink) to at least ``capacity`` nodes, keeping the contents."""
        if capacity <= self.capacity:
            return
        new = max(capacity, 2 * self.capacity)
        grow = new - self.capacity
        self.node_visits = np.concatenate([self.node_visits, np.zeros(grow, np.int64)])
        pad = np.zeros((grow, self.n_actions))
        self.action_visits = np.concatenate([self.action_visits, pad.astype(np.int64)])
        self.action_values = np.concatenate([self.action_values, pad])
        self.children = np.concatenate(
            [self.children, np.full((grow, self.n_actions, self.n_observations), -1, np.int32)]
        )
        self.capacity = new


@dataclass(frozen=True)
class SearchResult:
    simulations: int
    tree_nodes: int
    planning_s: float


def search(
    model: CompiledModel,
    tree: ArrayTree,
    seed: int,
    root_cdf: NDArray[np.float64],
    root_x: NDArray[np.float64],
    *,
    max_simulations: int,
    max_time_s: float | None,
    max_depth: int,
    exploration_constant: float,
    greedy_rollout: bool,
    chunk: int = 256,
) -> SearchResult:
    """Build a fresh tree in ``tree`` from the root belief.

    Args:
        model: the compiled model.
        tree: reusable arrays (cleared here).
        seed: 32-bit seed of this decision's random stream (:func:`~sapomdp.compiled.mt19937.
            stream_state`).
        root_cdf: inverse-CDF table of the root's hidden index
            (:func:`~sapomdp.solvers.random_stream.inverse_cdf` of its probabilities).
        root_x: the known part of the root state (``model.state_size``,), e.g. the end-effector
            position in m.
        max_simulations: simulation budget.
        max_time_s: wall-clock budget, s, checked every ``chunk`` simulations; ``None`` = none.
        max_depth: effective search depth, steps.
        exploration_constant: UCB1 ``c``.
        greedy_rollout: rollouts take the model's rollout action (else uniformly random).
    """
    start = time.perf_counter()
    tree.clear()
    root_x = np.ascontiguousarray(root_x, dtype=np.float64)
    root_cdf = np.ascontiguousarray(root_cdf, dtype=np.float64)
    kernel = search_entry(type(model.data))
    deadline = None if max_time_s is None else start + max_time_s
    rng = stream_state(seed)
    done = 0
    while done < max_simulations:
        batch = max_simulations - done if deadline is None else min(chunk, max_simulations - done)
        tree.reserve(tree.size + batch + 1)
        with warnings.catch_warnings():
            # Compiling inlines the model's step into the kernel (``inline="always"``: a call
            # to a cached step passes each array field by field, 2-3x the cost of Tiger's and
            # RockSample's steps, #26); numba's IR inliner then reports variables "not in
            # scope" from an internal pedantic check. The trees are unchanged (the seeded-tree
            # and Python-reference tests), so only this category is silenced, only here.
            warnings.simplefilter("ignore", NumbaIRAssumptionWarning)
            ran, size = kernel(
                model.data, model.scratch_size, float(model.discount), root_cdf, root_x,
                int(batch), int(max_depth), float(exploration_constant), bool(greedy_rollout),
                tree.node_visits, tree.action_visits, tree.action_values, tree.children,
                int(tree.size), rng,
            )  # fmt: skip
        done += ran
        tree.size = size
        if deadline is not None and time.perf_counter() >= deadline:
            break
    return SearchResult(done, tree.size, time.perf_counter() - start)


def warm_up(model: CompiledModel) -> float:
    """Compile (or load from numba's cache) ``model``'s kernel with a tiny search; returns the
    seconds it took — the first-call compile time on a fresh cache."""
    start = time.perf_counter()
    tree = ArrayTree(model.n_actions, model.n_observations, 64)
    uniform = np.full(1, 1.0)
    search(
        model, tree, 0, uniform, np.zeros(model.state_size), max_simulations=8,
        max_time_s=None, max_depth=5, exploration_constant=1.0,
        greedy_rollout=model.has_rollout_policy,
    )  # fmt: skip
    return time.perf_counter() - start
