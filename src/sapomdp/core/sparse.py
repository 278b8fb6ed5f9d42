"""Sparse tabular POMDPs and their exact belief update.

A :class:`SparseTabularPOMDP` is the sparse twin of :class:`~sapomdp.core.tabular.TabularPOMDP`:
per action ``a`` a CSR transition matrix ``T[a]`` (``S × S``, rows ``s``, columns ``s'``) and a CSR
observation matrix ``O[a]`` (``S × Z``, rows indexed by the *end* state ``s'``), and the expected
immediate reward ``R[a, s]`` as a dense ``(A, S)`` array. Memory is O(A·S + nnz), so models with
tens of thousands of states (RockSample(7, 8): 12 545) fit easily. Validation and error messages
mirror the dense model's: every row is checked, rows within
:data:`~sapomdp.core.tabular.ROW_SUM_TOLERANCE` of summing to 1 are renormalised exactly, and a
:class:`~sapomdp.core.tabular.TabularModelError` names the first bad row. Rewards are in the
model's units per step; the discount is per step.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from sapomdp.core.belief import CategoricalBelief, FloatArray
from sapomdp.core.pomdp import Step
from sapomdp.core.tabular import (
    ROW_SUM_TOLERANCE,
    BoolArray,
    TabularModelError,
    TabularPOMDP,
    _default_labels,
    _frozen,
)

#: Largest ``A·S²`` :meth:`SparseTabularPOMDP.to_dense` builds (2**24 entries = 128 MiB).
MAX_DENSE_ENTRIES = 2**24

#: A CSR matrix (``scipy.sparse.csr_matrix``); scipy ships no type stubs.
CSR = Any


def _csr(matrix: Any, shape: tuple[int, int], name: str, a: int) -> CSR:
    """``matrix`` (dense or any scipy.sparse form) as canonical float64 CSR of ``shape``, a copy
    (another model's read-only matrices are accepted)."""
    out = sp.csr_matrix(matrix, dtype=np.float64, copy=True)
    if out.shape != shape:
        raise TabularModelError(f"{name}[{a}] must have shape {shape}, got {out.shape}", name, (a,))
    out.sum_duplicates()
    out.eliminate_zeros()
    out.sort_indices()
    return out


@dataclass(frozen=True, eq=False)
class SparseTabularPOMDP:
    """A validated sparse POMDP. Build one with :meth:`from_matrices` or :meth:`from_dense`.

    Attributes:
        T: per action, the CSR transition matrix ``T[a][s, s']``; each row sums to 1.
        O: per action, the CSR observation matrix ``O[a][s', o]`` given the end state.
        R: expected immediate reward ``R[a, s]``, shape ``(A, S)``.
        discount: per-step discount factor γ in [0, 1].
        initial: initial state distribution, shape ``(S,)``.
        terminal: ``terminal[s]`` marks states that end an episode; they must be absorbing with
            zero reward (as in the dense model).
    """

    T: tuple[CSR, ...]
    O: tuple[CSR, ...]
    R: FloatArray
    discount: float
    initial: FloatArray
    terminal: BoolArray
    state_labels: tuple[str, ...]
    action_labels: tuple[str, ...]
    observation_labels: tuple[str, ...]
    _O_csc: tuple[CSR, ...] = field(init=False, repr=False)

    @classmethod
    def from_matrices(
        cls,
        T: Sequence[Any],
        O: Sequence[Any],
        R: ArrayLike,
        discount: float,
        initial: ArrayLike | None = None,
        *,
        terminal: ArrayLike | None = None,
        state_labels: Sequence[str] | None = None,
        action_labels: Sequence[str] | None = None,
        observation_labels: Sequence[str] | None = None,
    ) -> SparseTabularPOMDP:
        """Validate and build a model from one ``S × S`` and one ``S × Z`` matrix per action
        (dense arrays or scipy.sparse matrices) and ``R[a, s]``. ``initial`` defaults to uniform,
        ``terminal`` to none, labels to ``"0", "1", ...``."""
        if len(T) == 0 or len(T) != len(O):
            raise TabularModelError(
                f"need one T and one O matrix per action (A ≥ 1), got {len(T)} and {len(O)}", "T"
            )
        first = sp.csr_matrix(T[0]).shape
        n_s = int(first[0])
        if first[0] != first[1] or n_s == 0:
            raise TabularModelError(f"T[0] must be square with S ≥ 1, got {first}", "T")
        n_o = int(sp.csr_matrix(O[0]).shape[1])
        if n_o == 0:
            raise TabularModelError("O must have at least one observation", "O")
        t = tuple(_csr(m, (n_s, n_s), "T", a) for a, m in enumerate(T))
        o = tuple(_csr(m, (n_s, n_o), "O", a) for a, m in enumerate(O))
        b0 = np.full(n_s, 1.0 / n_s) if initial is None else np.asarray(initial, dtype=np.float64)
        term = np.zeros(n_s, bool) if terminal is None else np.asarray(terminal, dtype=bool)
        return cls(
            T=t,
            O=o,
            R=np.asarray(R, dtype=np.float64),
            discount=float(discount),
            initial=b0,
            terminal=term,
            state_labels=_default_labels(state_labels, n_s, "state"),
            action_labels=_default_labels(action_labels, len(t), "action"),
            observation_labels=_default_labels(observation_labels, n_o, "observation"),
        )

    @classmethod
    def from_dense(cls, model: TabularPOMDP) -> SparseTabularPOMDP:
        """The same model with sparse tables."""
        return cls.from_matrices(
            list(model.T),
            list(model.O),
            model.R,
            model.discount,
            model.initial,
            terminal=model.terminal,
            state_labels=model.state_labels,
            action_labels=model.action_labels,
            observation_labels=model.observation_labels,
        )

    def __post_init__(self) -> None:
        n_a, n_s = len(self.T), self.initial.shape[0] if self.initial.ndim == 1 else -1
        n_o = len(self.observation_labels)
        if n_a == 0 or len(self.O) != n_a:
            raise TabularModelError("need one T and one O matrix per action", "T")
        for a in range(n_a):
            if self.T[a].shape != (n_s, n_s) or self.O[a].shape != (n_s, n_o):
                raise TabularModelError(
                    f"T[{a}] must be ({n_s}, {n_s}) and O[{a}] ({n_s}, {n_o}) to match the "
                    f"start ({n_s},)",
                    "T",
                    (a,),
                )
        names = (self.action_labels, self.state_labels, self.observation_labels)
        if (len(names[0]), len(names[1])) != (n_a, n_s):
            raise TabularModelError("label counts do not match the matrix shapes", "labels")
        if not 0.0 <= self.discount <= 1.0:
            raise TabularModelError(f"discount must be in [0, 1], got {self.discount}", "discount")
        if self.R.shape != (n_a, n_s) or not np.isfinite(self.R).all():
            raise TabularModelError(f"R must be a finite ({n_a}, {n_s}) array", "R")
        if self.terminal.shape != (n_s,):
            raise TabularModelError(f"terminal must have shape ({n_s},)", "terminal")
        object.__setattr__(
            self, "T", tuple(self._rows(m, "T", a, "s'") for a, m in enumerate(self.T))
        )
        not_absorbing = np.flatnonzero(self.terminal & ~self.absorbing_states())
        if not_absorbing.size:
            s = int(not_absorbing[0])
            raise TabularModelError(
                f"terminal state {self.state_labels[s]} must be absorbing with zero reward",
                "terminal",
                (0, s),
            )
        object.__setattr__(
            self, "O", tuple(self._rows(m, "O", a, "o") for a, m in enumerate(self.O))
        )
        start = self._rows(sp.csr_matrix(self.initial[None, :]), "start", 0, "s").toarray()[0]
        object.__setattr__(self, "initial", _frozen(start))
        object.__setattr__(self, "R", _frozen(self.R))
        object.__setattr__(self, "terminal", _frozen(self.terminal, bool))
        object.__setattr__(self, "_O_csc", tuple(m.tocsc() for m in self.O))

    def _rows(self, matrix: CSR, name: str, a: int, over: str) -> CSR:
        """Check every row of ``matrix`` (a distribution) and renormalise it exactly."""
        m = _csr(matrix, matrix.shape, name, a)
        data = m.data
        bad = ~np.isfinite(data) | (data < 0)
        if bad.any():
            s = int(np.searchsorted(m.indptr, int(np.flatnonzero(bad)[0]), side="right") - 1)
            raise TabularModelError(
                f"{self._where(name, a, s)} has a negative or non-finite entry", name, (a, s)
            )
        sums = np.asarray(m.sum(axis=1)).ravel()
        wrong = np.abs(sums - 1.0) > ROW_SUM_TOLERANCE
        if wrong.any():
            s = int(np.flatnonzero(wrong)[0])
            raise TabularModelError(
                f"{self._where(name, a, s)} sums to {sums[s]:.6g} over {over}, not 1 "
                f"(tolerance {ROW_SUM_TOLERANCE:g})",
                name,
                (a, s),
            )
        m.data = data / np.repeat(sums, np.diff(m.indptr))
        m.data.setflags(write=False)
        return m

    def _where(self, name: str, a: int, s: int) -> str:
        if name == "start":
            return "the start distribution"
        state = "s'" if name == "O" else "s"
        return f"{name} row (a={self.action_labels[a]}, {state}={self.state_labels[s]})"

    # --- sizes -------------------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        return int(self.initial.shape[0])

    @property
    def n_actions(self) -> int:
        return len(self.T)

    @property
    def n_observations(self) -> int:
        return len(self.observation_labels)

    @property
    def nnz(self) -> int:
        """Stored non-zero entries of all T and O matrices."""
        return sum(int(m.nnz) for m in (*self.T, *self.O))

    @property
    def nbytes(self) -> int:
        """Bytes held by the tables (CSR data, indices and pointers; R, start and flags)."""
        tables = sum(m.data.nbytes + m.indices.nbytes + m.indptr.nbytes for m in self.T)
        tables += 2 * sum(m.data.nbytes + m.indices.nbytes + m.indptr.nbytes for m in self.O)
        return int(tables + self.R.nbytes + self.initial.nbytes + self.terminal.nbytes)

    # --- GenerativePOMDP ---------------------------------------------------------------------
    def step(self, state: int, action: int, rng: np.random.Generator) -> Step[int]:
        """Sample ``s' ~ T[a][s]``, ``o ~ O[a][s']`` (one uniform each, none for a row with a
        single entry); the reward is the expected ``R[a, s]``."""
        nxt = _sample_row(self.T[action], state, rng)
        obs = _sample_row(self.O[action], nxt, rng)
        return Step(nxt, obs, float(self.R[action, state]), bool(self.terminal[nxt]))

    def is_terminal(self, state: int) -> bool:
        return bool(self.terminal[state])

    def absorbing_states(self) -> BoolArray:
        """As :meth:`sapomdp.core.tabular.TabularPOMDP.absorbing_states`."""
        kept = np.all([m.diagonal() == 1.0 for m in self.T], axis=0)
        return np.asarray(kept & np.all(self.R == 0.0, axis=0), dtype=bool)

    def action_names(self) -> Sequence[str]:
        return self.action_labels

    def observation_names(self) -> Sequence[str]:
        return self.observation_labels

    # --- planning helpers --------------------------------------------------------------------
    def initial_belief(self) -> CategoricalBelief:
        return CategoricalBelief.from_probs(self.initial)

    def expected_next(self, values: FloatArray) -> FloatArray:
        """``E[V(s') | s, a]`` for a state-value vector ``values`` (S,), as an (A, S) array."""
        return np.stack([np.asarray(m @ values, dtype=np.float64) for m in self.T])

    def observation_column(self, action: int, observation: int) -> FloatArray:
        """``O[a][:, o]``: the likelihood of ``o`` for every end state, shape (S,)."""
        return np.asarray(self._O_csc[action][:, [observation]].toarray()[:, 0], np.float64)

    def observation_dense(self, action: int) -> FloatArray:
        """``O[a]`` as a dense ``(S, Z)`` array."""
        return np.asarray(self.O[action].toarray(), dtype=np.float64)

    def to_dense(self) -> TabularPOMDP:
        """The dense model; ``ValueError`` when ``A·S²`` exceeds :data:`MAX_DENSE_ENTRIES`."""
        n_a, n_s = self.n_actions, self.n_states
        if n_a * n_s * n_s > MAX_DENSE_ENTRIES:
            raise ValueError(
                f"{n_s} states and {n_a} actions need {n_a * n_s * n_s} dense entries "
                f"(limit {MAX_DENSE_ENTRIES})"
            )
        return TabularPOMDP.from_arrays(
            np.stack([m.toarray() for m in self.T]),
            np.stack([m.toarray() for m in self.O]),
            self.R,
            self.discount,
            self.initial,
            terminal=self.terminal,
            state_labels=self.state_labels,
            action_labels=self.action_labels,
            observation_labels=self.observation_labels,
        )

    def allclose(self, other: SparseTabularPOMDP | TabularPOMDP, atol: float = 1e-12) -> bool:
        """True when both models have the same tables (within ``atol``), discount and labels."""
        mine = (self.n_actions, self.n_states, self.n_observations)
        if mine != (other.n_actions, other.n_states, other.n_observations):
            return False
        for a in range(self.n_actions):
            for table, theirs in ((self.T, other.T), (self.O, other.O)):
                diff = table[a] - sp.csr_matrix(theirs[a])
                if diff.nnz and np.abs(diff.data).max() > atol:
                    return False
        return (
            bool(np.allclose(self.R, other.R, atol=atol, rtol=0))
            and bool(np.allclose(self.initial, other.initial, atol=atol, rtol=0))
            and abs(self.discount - other.discount) <= atol
            and self.state_labels == other.state_labels
            and self.action_labels == other.action_labels
            and self.observation_labels == other.observation_labels
        )


def _sample_row(matrix: CSR, row: int, rng: np.random.Generator) -> int:
    """A column of ``matrix[row]`` drawn by inverse CDF from one uniform; a row with a single
    entry (a deterministic transition or observation) takes no draw."""
    lo, hi = matrix.indptr[row], matrix.indptr[row + 1]
    if hi - lo == 1:
        return int(matrix.indices[lo])
    cum = np.cumsum(matrix.data[lo:hi])
    k = min(int(np.searchsorted(cum, rng.random() * cum[-1], side="right")), hi - lo - 1)
    return int(matrix.indices[lo + k])


@dataclass(frozen=True)
class SparseUpdater:
    """Exact Bayes filter for a :class:`SparseTabularPOMDP`:
    ``b'(s') ∝ O[a][s', o] Σ_s b(s) T[a][s, s']``, computed on the belief's support in probability
    space (the belief is normalised first, so only successors below ~1e-308 of the largest one
    underflow to zero) and returned in log space."""

    model: SparseTabularPOMDP

    def update(self, belief: CategoricalBelief, action: int, observation: int) -> CategoricalBelief:
        """Raises :class:`~sapomdp.core.belief.BeliefError` if ``observation`` is impossible."""
        support = np.flatnonzero(np.isfinite(belief.log_probs))
        weights = np.exp(belief.log_probs[support] - belief.log_probs[support].max())
        predicted = np.asarray(weights @ self.model.T[action][support], np.float64).ravel()
        posterior = predicted * self.model.observation_column(action, observation)
        with np.errstate(divide="ignore"):
            return CategoricalBelief(np.log(posterior))


#: Either tabular form; readers return one, solvers accept both.
TabularModel = TabularPOMDP | SparseTabularPOMDP
