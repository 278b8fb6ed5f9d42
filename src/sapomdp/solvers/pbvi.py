"""Point-based value iteration (Pineau, Gordon & Thrun 2003) with a sawtooth upper bound.

The lower bound is a set of alpha vectors backed up at a finite belief set ``B`` that grows from the
initial belief by expansion:

- ``ssea`` (stochastic simulation with explorative action, the paper's default): from each
  ``b ∈ B`` simulate one step for every action and keep the successor farthest (L1) from ``B``;
- ``ssra``: the same with one random action;
- ``ger`` (greedy error reduction): for each ``b`` take the action whose successors have the
  largest expected error bound ``ε(b') = Σ_s (b'(s) − b(s))·(R̄/(1−γ) − α(s))`` (R̄ = max or min
  reward by the sign), against the nearest point of ``B``, and add its worst successor.

Each backup sweep keeps, of the new and the previous vectors, those best at some point of ``B``
and the vectors they were built from (:mod:`sapomdp.solvers.vector_set`), so the lower bound at
``b0`` never decreases and the set stays uniformly improvable. The upper bound starts as the fast
informed bound and is improved by sawtooth backups at the points of ``B`` and the corners they can
reach. It is given as much work as the lower bound: each sweep, as many point backups as ``B``
has points, taken in turn from those candidates (a full pass over RockSample(7, 8)'s 12 545
corners had taken the whole 20 s). Counting work, not seconds, makes where the solver stops
the same on an idle and a loaded machine. The solver is anytime: it stops at the time or
iteration limit or when ``upper − lower ≤ target_gap`` at the initial belief, and reports both
bounds.

Its limit: the belief set grows breadth-first, one step from every point per expansion, so in
20 s on RockSample(7, 8) it holds beliefs a few moves from the start and none where a rock is
sampled — the lower bound stays at the best blind policy's 7.35, where HSVI's bound-guided
trials reach ≈ 18 (BENCHMARKS.md, #26). ``sapomdp solve`` therefore defaults to HSVI.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Literal

import numpy as np

from sapomdp.core.belief import FloatArray
from sapomdp.core.sparse import SparseTabularPOMDP, TabularModel
from sapomdp.solvers import sparse_bounds
from sapomdp.solvers.alpha import AlphaVectorPolicy, BoundPoint, IntArray, SolveStats
from sapomdp.solvers.bounds import (
    SawtoothUpperBound,
    backup,
    blind_lower_bound,
    fast_informed_bound,
    mdp_q_values,
    require_discounted,
    successors,
)
from sapomdp.solvers.vector_set import VectorSet

Expansion = Literal["ssea", "ssra", "ger"]


@dataclass(frozen=True)
class PBVISolver:
    """PBVI configuration.

    Attributes:
        max_time_s: wall-clock budget in seconds (checked between sweeps; a sweep may overrun).
        max_iterations: maximum number of backup sweeps over ``B``.
        expansions: maximum number of belief-set expansions (each at most doubles ``B``).
        sweeps_per_expansion: backup sweeps between expansions.
        target_gap: stop once ``upper − lower`` at the initial belief is at most this
            (reward units).
        expansion: how ``B`` grows (see the module docstring).
        max_beliefs: cap on ``|B|``.
        seed: seeds the expansion's simulation.
    """

    max_time_s: float = 10.0
    max_iterations: int = 1000
    expansions: int = 12
    sweeps_per_expansion: int = 10
    target_gap: float = 1e-3
    expansion: Expansion = "ssea"
    max_beliefs: int = 1000
    seed: int = 0

    def solve(self, model: TabularModel) -> AlphaVectorPolicy:
        require_discounted(model.discount, "PBVI")
        start = time.perf_counter()
        deadline = start + self.max_time_s
        rng = np.random.default_rng(self.seed)
        b0 = model.initial
        beliefs = b0[None, :].copy()
        vectors = VectorSet.blind(model, blind_lower_bound(model))
        q_upper = mdp_q_values(model, 1e-6, 10_000)
        upper = SawtoothUpperBound(fast_informed_bound(model, q_upper, deadline).max(axis=0))
        trace: list[BoundPoint] = []
        iterations = expansions = 0
        upper_turn = 0  # where the upper bound's next backups start among its candidates
        while True:
            for _ in range(self.sweeps_per_expansion):
                vectors = self._backup(model, vectors, beliefs)
                upper_turn = self._improve_upper(model, upper, beliefs, upper_turn)
                iterations += 1
                if iterations >= self.max_iterations or time.perf_counter() >= deadline:
                    break
            lower, up = float((vectors.alphas @ b0).max()), float(upper.value(b0[None])[0])
            trace.append(BoundPoint(time.perf_counter() - start, iterations, lower, up))
            if (
                up - lower <= self.target_gap
                or iterations >= self.max_iterations
                or time.perf_counter() >= deadline
            ):
                break
            if expansions < self.expansions and beliefs.shape[0] < self.max_beliefs:
                beliefs = self._expand(model, beliefs, vectors.alphas, rng)
                expansions += 1
        stats = SolveStats(
            "pbvi",
            lower,
            up,
            time.perf_counter() - start,
            iterations,
            beliefs.shape[0],
            tuple(trace),
        )
        return AlphaVectorPolicy(vectors.alphas, vectors.actions, stats)

    @staticmethod
    def _backup(model: TabularModel, vectors: VectorSet, beliefs: FloatArray) -> VectorSet:
        """Back up at every point of ``B`` and keep, of the new and the old vectors, those that are
        best at some point of ``B`` and what they continue with: the value never drops at ``B``
        (so at ``b0``) and the set stays uniformly improvable."""
        new_alphas, new_actions, _, choices = backup(model, vectors.alphas, beliefs)
        return vectors.with_backups(new_alphas, new_actions, choices, first=True).pruned(beliefs)

    @staticmethod
    def _improve_upper(
        model: TabularModel, upper: SawtoothUpperBound, beliefs: FloatArray, turn: int
    ) -> int:
        """Sawtooth backups at ``|B|`` candidates, the lower bound's work in a sweep: the corners of
        the states that ``B`` or its one-step successors can occupy (the only corners ``U`` uses
        there), then ``B`` newest first, from position ``turn`` on, wrapping round. Returns where
        the next sweep's backups start."""
        if isinstance(model, SparseTabularPOMDP):
            reach = sparse_bounds.reachable(model, beliefs)
            size = min(64, sparse_bounds.chunk_size(model))
        else:
            mass = beliefs.sum(axis=0)
            reach = np.flatnonzero((mass > 0) | (mass @ model.T.sum(axis=0) > 0))
            size = 64
        n_candidates = reach.size + beliefs.shape[0]
        order = (turn + np.arange(min(beliefs.shape[0], n_candidates))) % n_candidates
        for lo in range(0, order.size, size):
            picked = order[lo : lo + size]
            chunk = np.zeros((picked.size, model.n_states))
            is_corner = picked < reach.size
            chunk[np.flatnonzero(is_corner), reach[picked[is_corner]]] = 1.0
            chunk[~is_corner] = beliefs[::-1][picked[~is_corner] - reach.size]
            for b, u in zip(chunk, upper.q_values(model, chunk).max(axis=1), strict=True):
                upper.add(b, float(u))
        return int((turn + order.size) % n_candidates)

    def _expand(
        self, model: TabularModel, beliefs: FloatArray, alphas: FloatArray, rng: np.random.Generator
    ) -> FloatArray:
        sparse = isinstance(model, SparseTabularPOMDP)
        if not sparse:
            p_obs, nxt = successors(model, beliefs)
        r_max = model.R.max() / (1.0 - model.discount)
        r_min = model.R.min() / (1.0 - model.discount)
        added: list[FloatArray] = []
        for i in range(beliefs.shape[0]):
            if beliefs.shape[0] + len(added) >= self.max_beliefs:
                break
            if sparse:  # one belief's successors at a time: (A, O, S) rather than (n, A, O, S)
                p_one, nxt_one = successors(model, beliefs[i : i + 1])
                p_i, nxt_i = p_one[0], nxt_one[0]
            else:
                p_i, nxt_i = p_obs[i], nxt[i]
            if self.expansion == "ger":
                cands = nxt_i.reshape(-1, model.n_states)
                pool = np.vstack([beliefs, *added]) if added else beliefs
                nearest = _l1_to_nearest(cands, pool)[1]
                base = pool[nearest]
                alpha = alphas[(alphas @ base.T).argmax(axis=0)]
                diff = cands - base
                bound = np.where(diff >= 0, r_max - alpha, r_min - alpha)
                err = (diff * bound).sum(axis=1).reshape(model.n_actions, model.n_observations)
                err = np.where(p_i > 0, err, -np.inf)
                a = int(np.argmax((np.where(p_i > 0, p_i * err, 0.0)).sum(axis=1)))
                options = nxt_i[a, int(np.argmax(err[a]))][None]
            else:
                acts = (
                    range(model.n_actions)
                    if self.expansion == "ssea"
                    else [rng.integers(model.n_actions)]
                )
                options = np.stack(
                    [nxt_i[a, rng.choice(model.n_observations, p=p_i[a])] for a in acts]
                )
            pool = np.vstack([beliefs, *added]) if added else beliefs
            dist = _l1_to_nearest(options, pool)[0]
            j = int(np.argmax(dist))
            if dist[j] > 1e-9:
                added.append(options[j])
        return np.vstack([beliefs, *added]) if added else beliefs


def _l1_to_nearest(options: FloatArray, pool: FloatArray) -> tuple[FloatArray, IntArray]:
    """For each row of ``options`` (m, S), the L1 distance to the nearest row of ``pool`` (n, S)
    and that row's index, computed on the option's support (``Σ_{supp} |x − y| + Σ_{not supp} y``),
    so the cost is O(m·n·support) rather than O(m·n·S)."""
    dist = np.empty(options.shape[0])
    index = np.empty(options.shape[0], dtype=np.int64)
    totals = pool.sum(axis=1)
    for k, x in enumerate(options):
        supp = np.flatnonzero(x)
        near = pool[:, supp]
        d = np.abs(near - x[supp]).sum(axis=1) + (totals - near.sum(axis=1))
        index[k] = int(np.argmin(d))
        dist[k] = d[index[k]]
    return dist, index
