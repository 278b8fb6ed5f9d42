"""RockSample(n, k) (Smith & Simmons 2004).

A rover on an ``n × n`` grid knows its position but not which of ``k`` rocks are good. Conventions
followed here (implementations differ; these match the POMCP/DESPOT C++ except where noted):

- Coordinates ``(x, y)``, ``x`` growing east. The standard (7, 8) layout starts at (0, 3) with rocks
  at (2,0) (0,1) (3,1) (6,3) (2,4) (3,4) (5,5) (1,6); other ``(n, k)`` get a seeded random layout
  with the start at ``(0, n // 2)``.
- Actions, in order: ``north`` (y+1), ``south`` (y−1), ``east`` (x+1), ``west`` (x−1), ``sample``,
  ``check0 … check{k-1}``.
- A move off the north, south or west edge leaves the rover in place with reward 0 (stay-put; the
  ZMDP/APPL files make it terminal instead, POMCP adds −100). Moving east from ``x = n−1`` exits:
  +10 and the episode ends in an absorbing terminal state.
- ``sample`` on a rock: +10 if good, −10 if bad, and the rock becomes bad. Sampling where there is
  no rock does nothing (reward 0).
- Three observations: ``none`` (after moves and sample), ``good``, ``bad`` (after a check). A check
  of rock ``i`` at Euclidean distance ``d`` is correct with probability ``(1 + 2^(−d/d₀))/2``,
  ``d₀ = 20`` (the half-efficiency distance).
- Rock qualities start independent and uniform; γ = 0.95.

States are ints ``(x·n + y)·2^k + bits`` (bit ``i`` set = rock ``i`` good) plus one terminal state
``n²·2^k``; (7, 8) has 12 545. Transitions are deterministic, so the model stores a next-state table
and an observation table (sparse: O(A·S) memory, which makes (7, 8) cheap) and offers an exact
log-space updater. :meth:`RockSample.to_tabular` builds the dense :class:`TabularPOMDP` only when
``A·S² ≤ 2**24`` (e.g. (4, 4) with 257 states, (5, 5) with 801); (7, 8) is refused.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from sapomdp.compiled.model import CompiledModel
from sapomdp.core.belief import CategoricalBelief, FloatArray
from sapomdp.core.pomdp import Step
from sapomdp.core.sparse import SparseTabularPOMDP
from sapomdp.core.tabular import TabularPOMDP

IntArray = NDArray[np.int64]

NORTH, SOUTH, EAST, WEST, SAMPLE = 0, 1, 2, 3, 4
FIRST_CHECK = 5
OBS_NONE, OBS_GOOD, OBS_BAD = 0, 1, 2
OBSERVATION_NAMES = ("none", "good", "bad")

STANDARD_7_8_START = (0, 3)
STANDARD_7_8_ROCKS = ((2, 0), (0, 1), (3, 1), (6, 3), (2, 4), (3, 4), (5, 5), (1, 6))

#: Largest ``A·S²`` :meth:`RockSample.to_tabular` builds densely.
MAX_DENSE_ENTRIES = 2**24


@dataclass(frozen=True)
class RockSample:
    """RockSample on an ``n × n`` grid with rocks at ``rocks`` (cells ``(x, y)``).

    Rewards: ``exit_reward`` for leaving east, ``good_reward`` / ``bad_reward`` for sampling.
    ``half_efficiency_distance`` is in grid cells.
    """

    n: int
    rocks: tuple[tuple[int, int], ...]
    start: tuple[int, int]
    discount: float = 0.95
    half_efficiency_distance: float = 20.0
    exit_reward: float = 10.0
    good_reward: float = 10.0
    bad_reward: float = -10.0
    next_state: IntArray = field(init=False, repr=False)
    R: FloatArray = field(init=False, repr=False)
    O: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        n, k = self.n, len(self.rocks)
        cells = [*self.rocks, self.start]
        if n < 1 or any(not (0 <= x < n and 0 <= y < n) for x, y in cells):
            raise ValueError(f"rocks and start must lie on the {n}×{n} grid")
        if len(set(self.rocks)) != k:
            raise ValueError("two rocks share a cell")
        n_grid = n * n * 2**k
        idx = np.arange(n_grid)
        cell, bits = idx >> k, idx & (2**k - 1)
        x, y = cell // n, cell % n
        terminal = n_grid

        def at(xx: IntArray, yy: IntArray) -> IntArray:
            return np.asarray(((xx * n + yy) << k) | bits, dtype=np.int64)

        a_count = FIRST_CHECK + k
        nxt = np.empty((a_count, n_grid + 1), dtype=np.int64)
        rew = np.zeros((a_count, n_grid + 1))
        nxt[:, terminal] = terminal
        nxt[NORTH, :-1] = at(x, np.minimum(y + 1, n - 1))
        nxt[SOUTH, :-1] = at(x, np.maximum(y - 1, 0))
        nxt[EAST, :-1] = np.where(x == n - 1, terminal, at(np.minimum(x + 1, n - 1), y))
        rew[EAST, :-1] = np.where(x == n - 1, self.exit_reward, 0.0)
        nxt[WEST, :-1] = at(np.maximum(x - 1, 0), y)
        nxt[SAMPLE, :-1] = idx
        for i, (rx, ry) in enumerate(self.rocks):
            here = (x == rx) & (y == ry)
            good = (bits >> i) & 1 == 1
            nxt[SAMPLE, :-1] = np.where(here, idx & ~(1 << i), nxt[SAMPLE, :-1])
            rew[SAMPLE, :-1] += np.where(here, np.where(good, self.good_reward, self.bad_reward), 0)
            nxt[FIRST_CHECK + i] = np.append(idx, terminal)
        obs = np.zeros((a_count, n_grid + 1, 3))
        obs[:, :, OBS_NONE] = 1.0
        for i, (rx, ry) in enumerate(self.rocks):
            eff = (1.0 + 2.0 ** (-np.hypot(x - rx, y - ry) / self.half_efficiency_distance)) / 2
            p_good = np.where((bits >> i) & 1 == 1, eff, 1.0 - eff)
            obs[FIRST_CHECK + i, :-1] = np.stack([np.zeros(n_grid), p_good, 1.0 - p_good], 1)
        for name, value in (("next_state", nxt), ("R", rew), ("O", obs)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    # --- sizes -------------------------------------------------------------------------------
    @property
    def k(self) -> int:
        return len(self.rocks)

    @property
    def n_states(self) -> int:
        return self.n * self.n * 2**self.k + 1

    @property
    def terminal_state(self) -> int:
        return self.n_states - 1

    @property
    def n_actions(self) -> int:
        return FIRST_CHECK + self.k

    @property
    def n_observations(self) -> int:
        return 3

    def encode(self, x: int, y: int, good: Sequence[bool]) -> int:
        """State index of the rover at ``(x, y)`` with rock ``i`` good iff ``good[i]``."""
        bits = sum(1 << i for i, g in enumerate(good) if g)
        return ((x * self.n + y) << self.k) | bits

    # --- GenerativePOMDP ---------------------------------------------------------------------
    def step(self, state: int, action: int, rng: np.random.Generator) -> Step[int]:
        nxt = int(self.next_state[action, state])
        obs = OBS_NONE
        if action >= FIRST_CHECK and nxt != self.terminal_state:
            p_good = self.O[action, nxt, OBS_GOOD]
            # a sure reading (at the rock) takes no draw, as the sparse form's one-entry rows
            sure = p_good in (0.0, 1.0)
            obs = OBS_GOOD if (p_good == 1.0 if sure else rng.random() < p_good) else OBS_BAD
        return Step(nxt, obs, float(self.R[action, state]), nxt == self.terminal_state)

    def is_terminal(self, state: int) -> bool:
        return state == self.terminal_state

    def action_names(self) -> Sequence[str]:
        return ("north", "south", "east", "west", "sample", *(f"check{i}" for i in range(self.k)))

    def observation_names(self) -> Sequence[str]:
        return OBSERVATION_NAMES

    # --- beliefs and planning helpers --------------------------------------------------------
    def initial_distribution(self) -> FloatArray:
        """Rover at ``start``, every rock independently good with probability 1/2."""
        p = np.zeros(self.n_states)
        base = (self.start[0] * self.n + self.start[1]) << self.k
        p[base : base + 2**self.k] = 2.0**-self.k
        return p

    def initial_belief(self) -> CategoricalBelief:
        return CategoricalBelief.from_probs(self.initial_distribution())

    def updater(self) -> DeterministicUpdater:
        return DeterministicUpdater(self.next_state, self.O)

    def expected_next(self, values: FloatArray) -> FloatArray:
        """``V(s')`` for every (a, s); transitions are deterministic."""
        return np.asarray(values[self.next_state], dtype=np.float64)

    def to_tabular(self) -> TabularPOMDP:
        """The dense model; ``ValueError`` when ``A·S²`` exceeds :data:`MAX_DENSE_ENTRIES`."""
        n_a, n_s = self.n_actions, self.n_states
        if n_a * n_s * n_s > MAX_DENSE_ENTRIES:
            raise ValueError(
                f"RockSample({self.n},{self.k}) has {n_s} states; the dense table would need "
                f"{n_a * n_s * n_s} entries (limit {MAX_DENSE_ENTRIES}). Use the generative model."
            )
        T = np.zeros((n_a, n_s, n_s))
        T[np.arange(n_a)[:, None], np.arange(n_s)[None, :], self.next_state] = 1.0
        terminal = np.zeros(n_s, dtype=bool)
        terminal[-1] = True
        return TabularPOMDP.from_arrays(
            T,
            self.O,
            self.R,
            self.discount,
            self.initial_distribution(),
            terminal=terminal,
            action_labels=self.action_names(),
            observation_labels=OBSERVATION_NAMES,
        )

    def compiled_model(self) -> CompiledModel:
        """This model for the compiled POMCP backend: its step computed from the state's bits
        (:mod:`~sapomdp.problems.rocksample_compiled`; same steps, same draws); random
        rollouts — wrap it in :class:`~sapomdp.solvers.mdp_rollout.MDPRolloutModel` for
        MDP-greedy ones (its sparse tables, compiled)."""
        from sapomdp.problems.rocksample_compiled import rocksample_compiled_model  # lazy

        return rocksample_compiled_model(
            self.n,
            self.rocks,
            self.O,
            self.terminal_state,
            (self.exit_reward, self.good_reward, self.bad_reward),
            self.discount,
        )

    def to_sparse(self) -> SparseTabularPOMDP:
        """The model as a :class:`SparseTabularPOMDP` (one non-zero per T row), any size."""
        n_a, n_s = self.n_actions, self.n_states
        cols = np.arange(n_s)
        T = [
            sp.csr_matrix((np.ones(n_s), (cols, self.next_state[a])), shape=(n_s, n_s))
            for a in range(n_a)
        ]
        terminal = np.zeros(n_s, dtype=bool)
        terminal[-1] = True
        return SparseTabularPOMDP.from_matrices(
            T,
            [sp.csr_matrix(self.O[a]) for a in range(n_a)],
            self.R,
            self.discount,
            self.initial_distribution(),
            terminal=terminal,
            action_labels=self.action_names(),
            observation_labels=OBSERVATION_NAMES,
        )


@dataclass(frozen=True)
class DeterministicUpdater:
    """Exact log-space belief update for deterministic transitions ``s' = next_state[a, s]``
    and observation probabilities ``O[a, s', o]``; costs O(support of the belief)."""

    next_state: IntArray
    O: FloatArray

    def update(self, belief: CategoricalBelief, action: int, observation: int) -> CategoricalBelief:
        support = np.flatnonzero(np.isfinite(belief.log_probs))
        predicted = np.full(belief.n, -np.inf)
        np.logaddexp.at(predicted, self.next_state[action, support], belief.log_probs[support])
        with np.errstate(divide="ignore"):
            return CategoricalBelief(predicted + np.log(self.O[action, :, observation]))


def rocksample(n: int = 7, k: int = 8, seed: int = 0, discount: float = 0.95) -> RockSample:
    """RockSample(n, k): the standard layout for (7, 8), else ``k`` rocks on distinct random cells
    drawn with ``numpy.random.default_rng(seed)`` and the start at ``(0, n // 2)``."""
    if (n, k) == (7, 8):
        return RockSample(7, STANDARD_7_8_ROCKS, STANDARD_7_8_START, discount)
    if not 0 <= k <= n * n:
        raise ValueError(f"cannot place {k} rocks on a {n}×{n} grid")
    cells = np.random.default_rng(seed).choice(n * n, size=k, replace=False)
    return RockSample(n, tuple((int(c) // n, int(c) % n) for c in cells), (0, n // 2), discount)
