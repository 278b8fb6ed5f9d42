"""Tabular (flat, dense) POMDPs and their exact belief update.

A :class:`TabularPOMDP` holds ``T[a, s, s']``, ``O[a, s', o]`` (indexed by the *end* state, as in
the Cassandra format) and the expected immediate reward ``R[a, s]``. It is also a
:class:`~sapomdp.core.pomdp.GenerativePOMDP` whose states are ``int`` indices, so sample-based
planners run on it unchanged. Rewards are in the model's own units per step; the discount is per
step.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sapomdp.core.belief import CategoricalBelief, FloatArray
from sapomdp.core.pomdp import Step

BoolArray = NDArray[np.bool_]

#: How far a probability row may sum from 1 before the model is rejected; rows within the
#: tolerance are renormalised exactly.
ROW_SUM_TOLERANCE = 1e-5


class TabularModelError(ValueError):
    """A tabular model is malformed. ``table`` is ``"T"``, ``"O"``, ``"R"``, ``"start"``,
    ``"discount"``, ``"terminal"`` or ``"labels"``; ``index`` locates the bad row (``(a, s)`` for T
    and O, ``()`` when the whole table is wrong)."""

    def __init__(self, message: str, table: str, index: tuple[int, ...] = ()) -> None:
        super().__init__(message)
        self.table = table
        self.index = index


def _frozen(array: ArrayLike, dtype: type = np.float64) -> NDArray[np.float64]:
    out: NDArray[np.float64] = np.array(array, dtype=dtype)
    out.setflags(write=False)
    return out


def _default_labels(labels: Sequence[str] | None, n: int, what: str) -> tuple[str, ...]:
    if labels is None:
        return tuple(str(i) for i in range(n))
    out = tuple(str(x) for x in labels)
    if len(out) != n:
        raise TabularModelError(f"{len(out)} {what} names for {n} {what}s", "labels")
    if len(set(out)) != n:
        raise TabularModelError(f"{what} names are not unique: {list(out)}", "labels")
    return out


@dataclass(frozen=True, eq=False)
class TabularPOMDP:
    """A validated dense POMDP. Build one with :meth:`from_arrays`.

    Attributes:
        T: transition probabilities ``T[a, s, s']``, shape ``(A, S, S)``; each row sums to 1.
        O: observation probabilities ``O[a, s', o]`` given the end state, shape ``(A, S, Z)``.
        R: expected immediate reward ``R[a, s]`` for taking ``a`` in ``s``, shape ``(A, S)``.
        discount: per-step discount factor γ in [0, 1].
        initial: initial state distribution, shape ``(S,)``.
        terminal: ``terminal[s]`` is True for states that end an episode (simulation stops
            there). Terminal states must be absorbing with zero reward, so solvers, which ignore
            the flag, value them the same way.
    """

    T: FloatArray
    O: FloatArray
    R: FloatArray
    discount: float
    initial: FloatArray
    terminal: BoolArray
    state_labels: tuple[str, ...]
    action_labels: tuple[str, ...]
    observation_labels: tuple[str, ...]
    _log_T: FloatArray = field(init=False, repr=False)
    _log_O: FloatArray = field(init=False, repr=False)
    _cum_T: FloatArray = field(init=False, repr=False)
    _cum_O: FloatArray = field(init=False, repr=False)

    @classmethod
    def from_arrays(
        cls,
        T: ArrayLike,
        O: ArrayLike,
        R: ArrayLike,
        discount: float,
        initial: ArrayLike | None = None,
        *,
        terminal: ArrayLike | None = None,
        state_labels: Sequence[str] | None = None,
        action_labels: Sequence[str] | None = None,
        observation_labels: Sequence[str] | None = None,
    ) -> TabularPOMDP:
        """Validate and build a model.

        ``R`` may be ``R[a, s]`` or ``R[a, s, s', o]``; the latter is reduced to the expectation
        ``R[a, s] = Σ_{s', o} T[a, s, s'] O[a, s', o] R[a, s, s', o]``. ``initial`` defaults to
        uniform, ``terminal`` to no terminal states, labels to ``"0", "1", ...``.
        """
        t = np.asarray(T, dtype=np.float64)
        o = np.asarray(O, dtype=np.float64)
        r = np.asarray(R, dtype=np.float64)
        if t.ndim != 3 or t.shape[1] != t.shape[2] or 0 in t.shape:
            raise TabularModelError(
                f"T must have shape (A, S, S) with A, S ≥ 1, got {t.shape}", "T"
            )
        n_a, n_s, _ = t.shape
        if o.ndim != 3 or o.shape[:2] != (n_a, n_s) or o.shape[2] == 0:
            raise TabularModelError(f"O must have shape ({n_a}, {n_s}, Z), got {o.shape}", "O")
        if r.ndim == 4 and r.shape == (n_a, n_s, n_s, o.shape[2]):
            r = np.einsum("ast,ato,asto->as", t, o, r)
        elif r.shape != (n_a, n_s):
            raise TabularModelError(
                f"R must have shape ({n_a}, {n_s}) or ({n_a}, {n_s}, {n_s}, {o.shape[2]}), "
                f"got {r.shape}",
                "R",
            )
        b0 = np.full(n_s, 1.0 / n_s) if initial is None else np.asarray(initial, dtype=np.float64)
        if b0.shape != (n_s,):
            raise TabularModelError(f"the start must have shape ({n_s},), got {b0.shape}", "start")
        term = np.zeros(n_s, bool) if terminal is None else np.asarray(terminal, dtype=bool)
        return cls(
            T=t,
            O=o,
            R=r,
            discount=float(discount),
            initial=b0,
            terminal=term,
            state_labels=_default_labels(state_labels, n_s, "state"),
            action_labels=_default_labels(action_labels, n_a, "action"),
            observation_labels=_default_labels(observation_labels, o.shape[2], "observation"),
        )

    def __post_init__(self) -> None:
        n_a, n_s, n_o = self.O.shape
        if self.T.shape != (n_a, n_s, n_s) or self.initial.shape != (n_s,):
            raise TabularModelError(
                f"T must have shape ({n_a}, {n_s}, {n_s}) and the start ({n_s},) to match O", "T"
            )
        names = (self.action_labels, self.state_labels, self.observation_labels)
        if (len(names[0]), len(names[1]), len(names[2])) != (n_a, n_s, n_o):
            raise TabularModelError("label counts do not match the array shapes", "labels")
        if not 0.0 <= self.discount <= 1.0:
            raise TabularModelError(f"discount must be in [0, 1], got {self.discount}", "discount")
        if self.R.shape != (n_a, n_s) or not np.isfinite(self.R).all():
            raise TabularModelError("R must be a finite (A, S) array", "R")
        if self.terminal.shape != (n_s,):
            raise TabularModelError(f"terminal must have shape ({n_s},)", "terminal")
        object.__setattr__(self, "T", _frozen(self._rows(self.T, "T", "s'")))
        not_absorbing = np.flatnonzero(self.terminal & ~self.absorbing_states())
        if not_absorbing.size:
            s = int(not_absorbing[0])
            raise TabularModelError(
                f"terminal state {self.state_labels[s]} must be absorbing with zero reward",
                "terminal",
                (0, s),
            )
        object.__setattr__(self, "O", _frozen(self._rows(self.O, "O", "o")))
        start = self._rows(self.initial[None, None, :], "start", "s")[0, 0]
        object.__setattr__(self, "initial", _frozen(start))
        object.__setattr__(self, "R", _frozen(self.R))
        object.__setattr__(self, "terminal", _frozen(self.terminal, bool))
        with np.errstate(divide="ignore"):
            object.__setattr__(self, "_log_T", np.log(self.T))
            object.__setattr__(self, "_log_O", np.log(self.O))
        object.__setattr__(self, "_cum_T", np.cumsum(self.T, axis=2))
        object.__setattr__(self, "_cum_O", np.cumsum(self.O, axis=2))

    def _rows(self, table: FloatArray, name: str, over: str) -> FloatArray:
        """Check every distribution in ``table[..., :]`` and renormalise it exactly."""
        if not np.isfinite(table).all() or (table < 0).any():
            a, s = (int(i) for i in np.argwhere(~np.isfinite(table) | (table < 0))[0][:2])
            raise TabularModelError(
                f"{self._where(name, a, s)} has a negative or non-finite entry", name, (a, s)
            )
        sums = table.sum(axis=2)
        bad = np.abs(sums - 1.0) > ROW_SUM_TOLERANCE
        if bad.any():
            a, s = (int(i) for i in np.argwhere(bad)[0])
            raise TabularModelError(
                f"{self._where(name, a, s)} sums to {sums[a, s]:.6g} over {over}, not 1 "
                f"(tolerance {ROW_SUM_TOLERANCE:g})",
                name,
                (a, s),
            )
        return table / sums[:, :, None]

    def _where(self, name: str, a: int, s: int) -> str:
        if name == "start":
            return "the start distribution"
        state = "s'" if name == "O" else "s"
        return f"{name} row (a={self.action_labels[a]}, {state}={self.state_labels[s]})"

    # --- sizes -------------------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        return int(self.T.shape[1])

    @property
    def n_actions(self) -> int:
        return int(self.T.shape[0])

    @property
    def n_observations(self) -> int:
        return int(self.O.shape[2])

    # --- GenerativePOMDP ---------------------------------------------------------------------
    def step(self, state: int, action: int, rng: np.random.Generator) -> Step[int]:
        """Sample ``s' ~ T[a, s]``, ``o ~ O[a, s']``; the reward is the expected ``R[a, s]``."""
        cum_t = self._cum_T[action, state]
        nxt = min(int(np.searchsorted(cum_t, rng.random(), side="right")), self.n_states - 1)
        cum_o = self._cum_O[action, nxt]
        obs = min(int(np.searchsorted(cum_o, rng.random(), side="right")), self.n_observations - 1)
        return Step(nxt, obs, float(self.R[action, state]), bool(self.terminal[nxt]))

    def is_terminal(self, state: int) -> bool:
        return bool(self.terminal[state])

    def absorbing_states(self) -> BoolArray:
        """States every action keeps with probability 1 at zero reward: they may be marked
        terminal without changing any return (the Cassandra format cannot mark them)."""
        diagonal = self.T[:, np.arange(self.n_states), np.arange(self.n_states)]
        return np.all(diagonal == 1.0, axis=0) & np.all(self.R == 0.0, axis=0)

    def action_names(self) -> Sequence[str]:
        return self.action_labels

    def observation_names(self) -> Sequence[str]:
        return self.observation_labels

    # --- planning helpers --------------------------------------------------------------------
    def initial_belief(self) -> CategoricalBelief:
        return CategoricalBelief.from_probs(self.initial)

    def expected_next(self, values: FloatArray) -> FloatArray:
        """``E[V(s') | s, a]`` for a state-value vector ``values`` (S,), as an (A, S) array."""
        return np.asarray(self.T @ values, dtype=np.float64)

    def allclose(self, other: TabularPOMDP, atol: float = 1e-12) -> bool:
        """True when both models have the same arrays (within ``atol``), discount and labels."""
        same_shape = self.T.shape == other.T.shape and self.O.shape == other.O.shape
        return (
            same_shape
            and bool(np.allclose(self.T, other.T, atol=atol, rtol=0))
            and bool(np.allclose(self.O, other.O, atol=atol, rtol=0))
            and bool(np.allclose(self.R, other.R, atol=atol, rtol=0))
            and bool(np.allclose(self.initial, other.initial, atol=atol, rtol=0))
            and abs(self.discount - other.discount) <= atol
            and self.state_labels == other.state_labels
            and self.action_labels == other.action_labels
            and self.observation_labels == other.observation_labels
        )


@dataclass(frozen=True)
class DiscreteUpdater:
    """Exact Bayes filter for a :class:`TabularPOMDP`, computed in log space:
    ``log b'(s') = log O[a, s', o] + logsumexp_s (log b(s) + log T[a, s, s'])``, the log-sum-exp
    shifted by each column's maximum so no term underflows; only the belief's support is summed."""

    model: TabularPOMDP

    def update(self, belief: CategoricalBelief, action: int, observation: int) -> CategoricalBelief:
        """Raises :class:`~sapomdp.core.belief.BeliefError` if ``observation`` is impossible."""
        support = np.flatnonzero(np.isfinite(belief.log_probs))
        terms = belief.log_probs[support, None] + self.model._log_T[action, support]  # (s, s')
        peak = terms.max(axis=0)
        finite = np.where(np.isfinite(peak), peak, 0.0)
        with np.errstate(divide="ignore"):
            predicted = np.log(np.exp(terms - finite).sum(axis=0)) + finite
        return CategoricalBelief(predicted + self.model._log_O[action, :, observation])
