"""RockSample with Silver & Veness's preferred-action rollouts (the DESPOT library's C++ POMCP
``--prior DEFAULT``, ``RockSamplePOMCPPrior``).

The preferred action depends on the history, not on the state alone: which rocks were sampled,
what each rock's checks said and how often, and whether a rock was checked from its own cell.
The C++ replays the whole history at every rollout step; here the state carries a summary of
it (:class:`RockHistory`, updated by each step), so the policy reads the state: POMCP's
states are :class:`PreferredState` ``(RockSample state, summary)``, and the compiled form
(:func:`~sapomdp.problems.rocksample_compiled.preferred_rocksample_compiled_model`) keeps the
summary as the known state part ``x`` (``2 + 2k`` floats), step for step and draw for draw the
same as this Python model. The policy, in the C++ order:

- on an unsampled rock whose checks summed positive: ``sample``;
- if every unsampled rock's checks summed negative: ``east`` (toward the exit);
- else uniformly among the moves toward an unsampled rock whose checks did not sum negative
  (north, east, south, west) and the checks of unsampled rocks not checked from their own
  cell, with ``|sum| < 2`` and fewer than five checks;
- if that list is empty, uniformly among the legal actions (moves that stay on the grid,
  ``east`` always, checks of unsampled rocks, ``sample`` on an unsampled rock).

Not the C++'s: its tree also starts each new node's legal actions at count 0 and its illegal
ones at a large count, and its preferred ones at 10 visits of value 1 (``SmartCount``); here
only the rollouts use the policy.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from sapomdp.compiled.model import CompiledModel
from sapomdp.core.belief import CategoricalBelief
from sapomdp.core.pomdp import Step
from sapomdp.problems.rocksample import (
    EAST,
    FIRST_CHECK,
    NORTH,
    OBS_GOOD,
    SAMPLE,
    SOUTH,
    WEST,
    RockSample,
)


@dataclass(frozen=True)
class RockHistory:
    """What the preferred-action policy keeps of the history since the search's root.

    Attributes:
        sampled: bit ``i`` set: rock ``i`` was sampled.
        certain: bit ``i`` set: rock ``i`` was checked from its own cell.
        sums: per rock, its checks' results summed (+1 good, −1 bad).
        checks: per rock, how often it was checked.
    """

    sampled: int
    certain: int
    sums: tuple[int, ...]
    checks: tuple[int, ...]

    @classmethod
    def empty(cls, k: int) -> RockHistory:
        """Nothing done yet, ``k`` rocks."""
        return cls(0, 0, (0,) * k, (0,) * k)

    def as_vector(self) -> NDArray[np.float64]:
        """The compiled layout: ``[sampled, certain, *sums, *checks]`` (``2 + 2k`` floats)."""
        return np.array([self.sampled, self.certain, *self.sums, *self.checks], np.float64)

    def after(self, model: RockSample, state: int, action: int, observation: int) -> RockHistory:
        """The summary once ``action`` was taken in ``state`` and ``observation`` seen."""
        if state == model.terminal_state:
            return self
        x, y = divmod(state >> model.k, model.n)
        if action >= FIRST_CHECK:
            rock = action - FIRST_CHECK
            sums, checks = list(self.sums), list(self.checks)
            sums[rock] += 1 if observation == OBS_GOOD else -1
            checks[rock] += 1
            certain = self.certain | (1 << rock) if model.rocks[rock] == (x, y) else self.certain
            return RockHistory(self.sampled, certain, tuple(sums), tuple(checks))
        if action == SAMPLE and (x, y) in model.rocks:
            return replace(self, sampled=self.sampled | (1 << model.rocks.index((x, y))))
        return self


class PreferredState(NamedTuple):
    """A POMCP state of :class:`PreferredRockSample`: RockSample's state and the summary."""

    state: int
    history: RockHistory


@dataclass(frozen=True)
class PreferredRockSample:
    """``model`` whose rollout action is the preferred action (module docstring); its states
    are :class:`PreferredState`. Use it with ``rollout = model`` and a :class:`PreferredBelief`.
    """

    model: RockSample

    @property
    def discount(self) -> float:
        return self.model.discount

    @property
    def n_actions(self) -> int:
        return self.model.n_actions

    @property
    def n_observations(self) -> int:
        return self.model.n_observations

    def step(
        self, state: PreferredState, action: int, rng: np.random.Generator
    ) -> Step[PreferredState]:
        nxt, obs, reward, terminal = self.model.step(state.state, action, rng)
        history = state.history.after(self.model, state.state, action, obs)
        return Step(PreferredState(nxt, history), obs, reward, terminal)

    def is_terminal(self, state: PreferredState) -> bool:
        return self.model.is_terminal(state.state)

    def action_names(self) -> Sequence[str]:
        return self.model.action_names()

    def observation_names(self) -> Sequence[str]:
        return self.model.observation_names()

    def preferred_actions(self, state: PreferredState) -> tuple[list[int], bool]:
        """The preferred actions in the C++ order, and whether one of the two sure rules
        (``sample`` here, ``east`` when all look bad) chose it."""
        m, h = self.model, state.history
        x, y = divmod(state.state >> m.k, m.n)
        unsampled = [not (h.sampled >> i) & 1 for i in range(m.k)]
        if (x, y) in m.rocks:
            here = m.rocks.index((x, y))
            if unsampled[here] and h.sums[here] > 0:
                return [SAMPLE], True
        hopeful = [i for i in range(m.k) if unsampled[i] and h.sums[i] >= 0]
        if not hopeful:
            return [EAST], True
        toward = (
            (NORTH, any(m.rocks[i][1] > y for i in hopeful)),
            (EAST, any(m.rocks[i][0] > x for i in hopeful)),
            (SOUTH, any(m.rocks[i][1] < y for i in hopeful)),
            (WEST, any(m.rocks[i][0] < x for i in hopeful)),
        )
        actions = [a for a, wanted in toward if wanted]
        actions += [
            FIRST_CHECK + i
            for i in range(m.k)
            if unsampled[i] and not (h.certain >> i) & 1 and abs(h.sums[i]) < 2 and h.checks[i] < 5
        ]
        return actions, False

    def legal_actions(self, state: PreferredState) -> list[int]:
        """The C++ prior's legal actions, in its order."""
        m, h = self.model, state.history
        x, y = divmod(state.state >> m.k, m.n)
        moves = ((NORTH, y + 1 < m.n), (EAST, True), (SOUTH, y >= 1), (WEST, x >= 1))
        actions = [a for a, legal in moves if legal]
        actions += [FIRST_CHECK + i for i in range(m.k) if not (h.sampled >> i) & 1]
        if (x, y) in m.rocks and not (h.sampled >> m.rocks.index((x, y))) & 1:
            actions.append(SAMPLE)
        return actions

    def rollout_action(self, state: PreferredState, rng: np.random.Generator) -> int:
        """A preferred action uniformly, else a legal one: one draw ``⌊u·m⌋`` of the ``m``
        listed (the two sure rules take none)."""
        actions, sure = self.preferred_actions(state)
        if sure:
            return actions[0]
        if not actions:
            actions = self.legal_actions(state)
        return actions[int(rng.integers(len(actions)))]

    def compiled_model(self) -> CompiledModel:
        """This model for the compiled POMCP backend (same steps, same draws)."""
        from sapomdp.problems.rocksample_compiled import (  # lazy: numba
            preferred_rocksample_compiled_model,
        )

        m = self.model
        return preferred_rocksample_compiled_model(
            m.n, m.rocks, m.O, m.terminal_state,
            (m.exit_reward, m.good_reward, m.bad_reward), m.discount,
        )  # fmt: skip


@dataclass(frozen=True)
class PreferredBelief:
    """A RockSample belief and the history summary so far (empty at an episode's start): the
    root of a search of :class:`PreferredRockSample`. Both POMCP backends read it: the
    Python one samples :class:`PreferredState` roots, the compiled one reads ``probs`` and
    ``known_state`` (the summary's compiled layout)."""

    belief: CategoricalBelief
    history: RockHistory

    @property
    def probs(self) -> NDArray[np.float64]:
        return self.belief.probs

    @property
    def known_state(self) -> NDArray[np.float64]:
        return self.history.as_vector()

    def sample(self, rng: np.random.Generator) -> PreferredState:
        return PreferredState(self.belief.sample(rng), self.history)
