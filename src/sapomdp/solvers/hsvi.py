"""Heuristic search value iteration (Smith & Simmons 2004, 2005): point-based backups at the
beliefs that matter, found by depth-first trials from the initial belief guided by the bounds.

Each trial descends from ``b0``: at belief ``b`` (depth ``t``) it stops when
``U(b) − L(b) ≤ ε·γ^(−t)``, otherwise takes the action with the best upper-bound Q value and the
observation with the largest weighted excess gap ``P(o|b,a)·(U − L − ε·γ^(−t−1))``; on the way back
it backs up the alpha-vector lower bound and the sawtooth upper bound at every visited belief.
``ε`` shrinks with the gap at ``b0`` down to :attr:`HSVISolver.target_gap`. Lower vectors neither
maximal at any visited belief nor continued with by one that is are pruned
(:mod:`sapomdp.solvers.vector_set`: the set stays uniformly improvable).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from sapomdp.core.sparse import SparseTabularPOMDP, TabularModel
from sapomdp.solvers.alpha import AlphaVectorPolicy, BoundPoint, SolveStats
from sapomdp.solvers.bounds import (
    SawtoothUpperBound,
    backup,
    blind_lower_bound,
    fast_informed_bound,
    mdp_q_values,
    require_discounted,
    successors,
)
from sapomdp.solvers.planning_clock import PlanningClock
from sapomdp.solvers.vector_set import VectorSet


@dataclass(frozen=True)
class HSVISolver:
    """HSVI configuration.

    Attributes:
        max_time_s: budget in seconds (checked between trials), counted by ``clock``.
        max_trials: maximum number of trials from the initial belief.
        target_gap: ε, the gap at the initial belief to reach (reward units).
        max_depth: deepest belief a trial visits.
        gap_fraction: each trial aims at ``ε = max(target_gap, gap_fraction · current gap)`` at
            ``b0`` (adaptive precision: shallow trials first, deeper as the gap closes).
        clock: wall-clock or this process's CPU seconds (:class:`PlanningClock`; the fast
            informed bound at the start is always given ``max_time_s`` of wall-clock time).
    """

    max_time_s: float = 10.0
    max_trials: int = 100_000
    target_gap: float = 1e-3
    max_depth: int = 200
    gap_fraction: float = 0.5
    clock: PlanningClock = PlanningClock.WALL

    def solve(self, model: TabularModel) -> AlphaVectorPolicy:
        require_discounted(model.discount, "HSVI")
        clock = self.clock.reader()
        start = clock()
        deadline = start + self.max_time_s
        gamma, b0 = model.discount, model.initial
        vectors = VectorSet.blind(model, blind_lower_bound(model))
        q_upper = mdp_q_values(model, 1e-6, 10_000)
        wall_deadline = time.perf_counter() + self.max_time_s
        upper = SawtoothUpperBound(fast_informed_bound(model, q_upper, wall_deadline).max(axis=0))
        sparse = isinstance(model, SparseTabularPOMDP)  # keep visited beliefs as CSR rows
        visited: list[Any] = [sp.csr_matrix(b0) if sparse else b0]
        pruned_at = vectors.size
        trace: list[BoundPoint] = []
        trials = 0
        lower, up = float((vectors.alphas @ b0).max()), float(upper.value(b0[None])[0])
        while up - lower > self.target_gap and trials < self.max_trials:
            if clock() >= deadline:
                break
            path = [b0]
            threshold = max(self.target_gap, self.gap_fraction * (up - lower))
            while len(path) <= self.max_depth:
                b = path[-1]
                p_obs, nxt = successors(model, b[None])
                p_obs, nxt = p_obs[0], nxt[0]
                n_a, n_o, n_s = nxt.shape
                live = np.flatnonzero(p_obs.ravel() > 0)
                u_next = np.zeros(n_a * n_o)
                u_next[live] = upper.value(nxt.reshape(-1, n_s)[live])
                u_next = u_next.reshape(n_a, n_o)
                q_u = model.R @ b + gamma * (p_obs * u_next).sum(axis=1)
                if q_u.max() - (vectors.alphas @ b).max() <= threshold:
                    break
                a = int(np.argmax(q_u))
                l_next = (nxt[a] @ vectors.alphas.T).max(axis=1)
                threshold /= gamma
                excess = np.where(
                    p_obs[a] > 0, p_obs[a] * (u_next[a] - l_next - threshold), -np.inf
                )
                path.append(nxt[a, int(np.argmax(excess))])
            for b in reversed(path):
                vec, act, _, choice = backup(model, vectors.alphas, b[None])
                vectors = vectors.with_backups(vec, act, choice, first=False)
                upper.add(b, float(upper.q_values(model, b[None]).max()))
            visited.extend(sp.csr_matrix(b) if sparse else b for b in path[1:])
            if vectors.size > 2 * pruned_at:
                vectors = vectors.pruned(sp.vstack(visited) if sparse else np.array(visited))
                pruned_at = vectors.size
            trials += 1
            lower, up = float((vectors.alphas @ b0).max()), float(upper.value(b0[None])[0])
            trace.append(BoundPoint(clock() - start, trials, lower, up))
        stats = SolveStats("hsvi", lower, up, clock() - start, trials, len(visited), tuple(trace))
        return AlphaVectorPolicy(vectors.alphas, vectors.actions, stats)
