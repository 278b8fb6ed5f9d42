"""Point-based machinery for :class:`~sapomdp.core.sparse.SparseTabularPOMDP`: the same belief
successors, alpha-vector backups and bounds as :mod:`sapomdp.solvers.bounds`, computed with one
CSR product per action and, in backups, only over the states the projected beliefs can reach.

Beliefs and alpha vectors stay dense ``(n, S)`` / ``(K, S)`` arrays (S = 12 545 is 100 kB a
vector); what is never built is an ``(S, S)`` or ``(A·O·S, S)`` table. Batches are processed in
chunks so an ``(n, A, O, S)`` successor array stays small.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from sapomdp.core.belief import FloatArray
from sapomdp.core.sparse import SparseTabularPOMDP
from sapomdp.solvers.alpha import IntArray

#: Most floats of a successor array ``(n, A, O, S)`` built at once (2**22 = 32 MiB).
CHUNK_ENTRIES = 2**22


def chunk_size(model: SparseTabularPOMDP) -> int:
    """Beliefs per chunk so one chunk's successors hold at most :data:`CHUNK_ENTRIES` floats."""
    return max(1, CHUNK_ENTRIES // (model.n_actions * model.n_observations * model.n_states))


def predict(model: SparseTabularPOMDP, beliefs: FloatArray, action: int) -> FloatArray:
    """``b T_a`` for each row of ``beliefs`` (n, S)."""
    return np.asarray((model.T[action].T @ beliefs.T).T, dtype=np.float64)


def successors(model: SparseTabularPOMDP, beliefs: FloatArray) -> tuple[FloatArray, FloatArray]:
    """As :func:`sapomdp.solvers.bounds.successors`: ``P[n, a, o]`` and ``B[n, a, o, :]``."""
    n, n_s = beliefs.shape
    joint = np.empty((n, model.n_actions, model.n_observations, n_s))
    for a in range(model.n_actions):
        joint[:, a] = predict(model, beliefs, a)[:, None, :] * model.observation_dense(a).T[None]
    p_obs = joint.sum(axis=3)
    nxt = np.divide(joint, p_obs[..., None], out=np.zeros_like(joint), where=p_obs[..., None] > 0)
    return p_obs, nxt


def backup(
    model: SparseTabularPOMDP, alphas: FloatArray, beliefs: FloatArray
) -> tuple[FloatArray, IntArray, FloatArray, IntArray]:
    """As :func:`sapomdp.solvers.bounds.backup`; the observation scores are computed only on the
    states the projected beliefs reach, so the cost is O(A·n·O·reach·K) plus the CSR products."""
    n, n_s = beliefs.shape
    best_vec = np.empty((n, n_s))
    best_val = np.full(n, -np.inf)
    best_act = np.zeros(n, dtype=np.int64)
    best_choice = np.zeros((n, model.n_observations), dtype=np.int64)
    step = max(1, CHUNK_ENTRIES // (model.n_observations * n_s))
    for a in range(model.n_actions):
        o_a = model.observation_dense(a)
        pred = predict(model, beliefs, a)
        for lo in range(0, n, step):
            part = pred[lo : lo + step]
            reach = np.flatnonzero(part.any(axis=0))
            weighted = part[:, None, reach] * o_a[reach].T[None]  # (m, o, reach)
            scores = weighted @ alphas[:, reach].T  # (m, o, k)
            choice = scores.argmax(axis=2)
            future = (o_a.T[None] * alphas[choice]).sum(axis=1)  # (m, s')
            vec = model.R[a][None, :] + model.discount * np.asarray(model.T[a] @ future.T).T
            val = beliefs[lo : lo + step] @ model.R[a] + model.discount * scores.max(axis=2).sum(
                axis=1
            )
            better = val > best_val[lo : lo + step]
            idx = np.flatnonzero(better) + lo
            best_vec[idx], best_val[idx], best_act[idx] = vec[better], val[better], a
            best_choice[idx] = choice[better]
    return best_vec, best_act, best_val, best_choice


def blind_lower_bound(model: SparseTabularPOMDP) -> FloatArray:
    """``α_a = (I − γ T_a)⁻¹ R_a`` for each action by a sparse LU solve, shape (A, S)."""
    eye = sp.identity(model.n_states, format="csc")
    return np.stack(
        [
            np.asarray(spsolve((eye - model.discount * model.T[a]).tocsc(), model.R[a]))
            for a in range(model.n_actions)
        ]
    )


def fast_informed_bound(
    model: SparseTabularPOMDP, q_init: FloatArray, deadline: float
) -> FloatArray:
    """As :func:`sapomdp.solvers.bounds.fast_informed_bound`, with one sparse ``T_a diag(O_a,o)``
    per (action, observation) pair that can occur."""
    pairs = []
    for a in range(model.n_actions):
        o_a = model.O[a].tocsc()
        for o in range(model.n_observations):
            col = np.asarray(o_a[:, [o]].toarray()[:, 0])
            if col.any():
                pairs.append((a, (model.T[a] @ sp.diags(col)).tocsr()))
    q = q_init
    while time.perf_counter() < deadline:
        nxt = np.zeros_like(q)
        for a, m in pairs:
            nxt[a] += np.asarray(m @ q.T).max(axis=1)
        new = np.minimum(q, model.R + model.discount * nxt)
        done = np.abs(new - q).max() <= 1e-6
        q = new
        if done:
            break
    return q


def reachable(model: SparseTabularPOMDP, beliefs: FloatArray) -> IntArray:
    """States with mass in ``beliefs`` (n, S) or reachable from them in one step."""
    mass = beliefs.sum(axis=0)
    nxt = sum(predict(model, mass[None], a)[0] for a in range(model.n_actions))
    return np.flatnonzero((mass > 0) | (np.asarray(nxt) > 0))
