"""Shared point-based machinery for tabular models: belief successors, vectorised alpha-vector
backups, and the lower (blind-policy) and upper (QMDP, fast informed bound, sawtooth) bounds.

Belief points here are plain probability vectors (rows of an ``(n, S)`` array) so a batch of them
can be backed up with a few matrix products; policies accept log-space
:class:`~sapomdp.core.belief.CategoricalBelief` objects and convert.
"""

from __future__ import annotations

import time
from typing import Protocol

import numpy as np

from sapomdp.core.belief import FloatArray
from sapomdp.core.sparse import SparseTabularPOMDP, TabularModel
from sapomdp.errors import UserError
from sapomdp.solvers import sparse_bounds
from sapomdp.solvers.alpha import IntArray


class UnsupportedModelError(UserError):
    """The solver cannot handle this model (e.g. an undiscounted one); the message says why."""


class SupportsMDP(Protocol):
    """What QMDP needs: rewards ``R[a, s]``, a discount and ``E[V(s') | s, a]``."""

    @property
    def R(self) -> FloatArray: ...

    @property
    def discount(self) -> float: ...

    def expected_next(self, values: FloatArray) -> FloatArray: ...


def require_discounted(discount: float, solver: str) -> None:
    if not discount < 1.0:
        raise UnsupportedModelError(f"{solver} needs a discount below 1, the model has {discount}")


def mdp_q_values(model: SupportsMDP, tolerance: float, max_iterations: int) -> FloatArray:
    """Value iteration for the fully observable MDP, started from ``max R / (1 − γ)`` so every
    iterate is an upper bound on ``Q*``; stops when an update moves no entry more than
    ``tolerance`` (reward units). Returns ``Q[a, s]``."""
    gamma = model.discount
    q = np.full(model.R.shape, model.R.max() / (1.0 - gamma))
    for _ in range(max_iterations):
        new = model.R + gamma * model.expected_next(q.max(axis=0))
        done = np.abs(new - q).max() <= tolerance
        q = new
        if done:
            break
    return q


def fast_informed_bound(model: TabularModel, q_init: FloatArray, deadline: float) -> FloatArray:
    """Fast informed bound (Hauskrecht 2000), ``Q(a,s) = R(a,s) + γ Σ_o max_a' Σ_s' T O Q(a',s')``,
    iterated from an upper bound ``q_init`` (so every iterate is an upper bound) until it moves
    less than 1e-6 or ``deadline`` (``time.perf_counter()`` seconds) passes."""
    if isinstance(model, SparseTabularPOMDP):
        return sparse_bounds.fast_informed_bound(model, q_init, deadline)
    n_a, n_s, n_o = model.O.shape
    to = (model.T[:, None, :, :] * model.O.transpose(0, 2, 1)[:, :, None, :]).reshape(-1, n_s)
    q = q_init
    while time.perf_counter() < deadline:
        nxt = (to @ q.T).reshape(n_a, n_o, n_s, n_a).max(axis=3).sum(axis=1)
        new = np.minimum(q, model.R + model.discount * nxt)
        done = np.abs(new - q).max() <= 1e-6
        q = new
        if done:
            break
    return q


def blind_lower_bound(model: TabularModel) -> FloatArray:
    """Values of the blind policies "always do ``a``": ``α_a = (I − γ T_a)⁻¹ R_a``, shape (A, S).

    Each is the exact value of a real policy, hence a lower bound, and the set is uniformly
    improvable, so point-based backups from it never lower the bound."""
    if isinstance(model, SparseTabularPOMDP):
        return sparse_bounds.blind_lower_bound(model)
    eye = np.eye(model.n_states)
    return np.stack(
        [
            np.linalg.solve(eye - model.discount * model.T[a], model.R[a])
            for a in range(model.n_actions)
        ]
    )


def successors(model: TabularModel, beliefs: FloatArray) -> tuple[FloatArray, FloatArray]:
    """For beliefs ``(n, S)``: ``P[n, a, o] = Pr(o | b, a)`` and the updated beliefs
    ``B[n, a, o, :]`` (zero rows where ``P = 0``)."""
    if isinstance(model, SparseTabularPOMDP):
        return sparse_bounds.successors(model, beliefs)
    pred = np.matmul(beliefs[None, :, :], model.T).transpose(1, 0, 2)  # (n, a, s')
    joint = pred[:, :, None, :] * model.O.transpose(0, 2, 1)[None]  # (n, a, o, s')
    p_obs = joint.sum(axis=3)
    nxt = np.divide(joint, p_obs[..., None], out=np.zeros_like(joint), where=p_obs[..., None] > 0)
    return p_obs, nxt


def backup(
    model: TabularModel, alphas: FloatArray, beliefs: FloatArray
) -> tuple[FloatArray, IntArray, FloatArray, IntArray]:
    """Point-based Bellman backup of the alpha set ``(K, S)`` at each belief ``(n, S)``.

    For each action, the best vector per observation is chosen by projecting the belief forward
    (``(b T_a) ∘ O_a[:, o] · α_k``), so the cost is O(A·n·(O·S·K + S²)). Returns the new vectors
    ``(n, S)``, their actions ``(n,)``, their values at the beliefs ``(n,)`` and the vectors they
    were built from (``(n, O)`` indices into ``alphas``, one per observation: the plan's
    continuation, see :mod:`sapomdp.solvers.vector_set`). Sparse models use
    :func:`sapomdp.solvers.sparse_bounds.backup`.
    """
    if isinstance(model, SparseTabularPOMDP):
        return sparse_bounds.backup(model, alphas, beliefs)
    n_a, n_s, _ = model.O.shape
    n = beliefs.shape[0]
    best_vec = np.empty((n, n_s))
    best_val = np.full(n, -np.inf)
    best_act = np.zeros(n, dtype=np.int64)
    best_choice = np.zeros((n, model.n_observations), dtype=np.int64)
    for a in range(n_a):
        weighted = (beliefs @ model.T[a])[:, None, :] * model.O[a].T[None]  # (n, o, s')
        scores = weighted @ alphas.T  # (n, o, k)
        choice = scores.argmax(axis=2)  # (n, o)
        future = (model.O[a].T[None] * alphas[choice]).sum(axis=1)  # (n, s')
        vec = model.R[a][None, :] + model.discount * future @ model.T[a].T
        val = beliefs @ model.R[a] + model.discount * scores.max(axis=2).sum(axis=1)
        better = val > best_val
        best_vec[better], best_val[better], best_act[better] = vec[better], val[better], a
        best_choice[better] = choice[better]
    return best_vec, best_act, best_val, best_choice


class SawtoothUpperBound:
    """Upper bound ``U(b) = min(b·v, min_i b·v + (u_i − b_i·v) · min_{s: b_i(s)>0} b(s)/b_i(s))``
    from corner values ``v`` (S,) and interior points ``(b_i, u_i)`` (Hauskrecht 2000; HSVI).

    Points are stored sparsely, as their supports concatenated (CSR-like: ``_idx``, ``_inv`` =
    ``1/b_i(s)``, ``_prob`` and row starts), so evaluating ``n`` beliefs against ``m`` points costs
    O(n·Σ_i |supp b_i|) rather than O(n·m·S) or O(n·m·max support). Values only decrease:
    :meth:`add` keeps a new point only if it tightens the bound."""

    def __init__(self, corners: FloatArray) -> None:
        self.corners = np.array(corners, dtype=np.float64)
        self._values = np.empty(0)
        self._idx = np.empty(0, dtype=np.int64)  # support indices of every point, concatenated
        self._prob = np.empty(0)  # b_i(s) on the supports
        self._inv = np.empty(0)  # 1 / b_i(s)
        self._starts = np.empty(0, dtype=np.int64)  # where each point's support begins
        self._pending: list[tuple[IntArray, FloatArray, float]] = []
        self._index: dict[bytes, int] = {}

    @property
    def n_points(self) -> int:
        return int(self._values.size) + len(self._pending)

    @property
    def values(self) -> FloatArray:
        """``u_i`` of the interior points, in the order they were added."""
        self._flush()
        return self._values

    def _flush(self) -> None:
        if not self._pending:
            return
        self._starts = np.concatenate(
            [
                self._starts,
                self._idx.size + np.cumsum([0] + [p[0].size for p in self._pending])[:-1],
            ]
        )
        self._idx = np.concatenate([self._idx, *(p[0] for p in self._pending)])
        self._prob = np.concatenate([self._prob, *(p[1] for p in self._pending)])
        self._inv = 1.0 / self._prob
        self._values = np.append(self._values, [p[2] for p in self._pending])
        self._pending = []

    def value(self, beliefs: FloatArray) -> FloatArray:
        """``U`` at each row of ``beliefs`` (n, S)."""
        self._flush()
        base = beliefs @ self.corners
        if self._values.size == 0:
            return base
        weighted = self._prob * self.corners[self._idx]
        excess = self._values - np.add.reduceat(weighted, self._starts)  # (m,) ≤ 0
        out = base.copy()
        chunk = max(1, 2**22 // self._idx.size)
        for lo in range(0, beliefs.shape[0], chunk):
            gathered = beliefs[lo : lo + chunk][:, self._idx] * self._inv[None]
            ratio = np.minimum.reduceat(gathered, self._starts, axis=1)  # (n, m)
            interp = base[lo : lo + chunk, None] + ratio * excess[None, :]
            out[lo : lo + chunk] = np.minimum(out[lo : lo + chunk], interp.min(axis=1))
        return out

    def add(self, belief: FloatArray, value: float) -> None:
        """Record ``U(belief) ≤ value``."""
        corner = int(np.argmax(belief))
        if belief[corner] >= 1.0 - 1e-12:
            self.corners[corner] = min(self.corners[corner], value)
        elif (i := self._index.get(belief.tobytes())) is not None:
            self._flush()
            self._values[i] = min(self._values[i], value)
        elif value < float(self.value(belief[None])[0]) - 1e-12:
            self._index[belief.tobytes()] = self.n_points
            support = np.flatnonzero(belief > 0)
            self._pending.append((support, belief[support], value))

    def q_values(self, model: TabularModel, beliefs: FloatArray) -> FloatArray:
        """One-step lookahead ``Q_U(b, a) = b·R_a + γ Σ_o P(o|b,a) U(b_ao)``, shape (n, A);
        ``U`` is evaluated only at the successors with ``P > 0``."""
        p_obs, nxt = successors(model, beliefs)
        n, n_a, n_o, n_s = nxt.shape
        future = np.zeros(n * n_a * n_o)
        live = np.flatnonzero(p_obs.ravel() > 0)
        future[live] = self.value(nxt.reshape(-1, n_s)[live])
        future = future.reshape(n, n_a, n_o)
        return beliefs @ model.R.T + model.discount * (p_obs * future).sum(axis=2)
