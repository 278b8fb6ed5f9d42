"""MDP-greedy rollouts for POMCP on tabular models.

Random rollouts value Tiger-like problems badly (a random policy opens the tiger's door half the
time, so leaf values have a spread of hundreds and swamp differences of a few units). Acting on
the fully observable MDP's greedy action for the *sampled* state gives low-variance leaf values:
optimistic, but alike for every branch, so the tree's own statistics decide.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from sapomdp.compiled.model import CompiledModel
from sapomdp.core.belief import FloatArray
from sapomdp.core.pomdp import Step
from sapomdp.core.sparse import SparseTabularPOMDP, TabularModel
from sapomdp.core.tabular import TabularPOMDP
from sapomdp.solvers.bounds import SupportsMDP, mdp_q_values


@runtime_checkable
class HasSparseForm(Protocol):
    """A model with an equivalent :class:`SparseTabularPOMDP` (e.g. the RockSample generator),
    compiled through that form."""

    def to_sparse(self) -> SparseTabularPOMDP: ...


class TabularLike(SupportsMDP, Protocol):
    """What :class:`MDPRolloutModel` wraps: a generative model over int states with the MDP
    tables QMDP uses (a tabular model, or a generator such as RockSample)."""

    @property
    def n_actions(self) -> int: ...

    @property
    def n_observations(self) -> int: ...

    def step(self, state: int, action: int, rng: np.random.Generator) -> Step[int]: ...

    def is_terminal(self, state: int) -> bool: ...

    def action_names(self) -> Sequence[str]: ...

    def observation_names(self) -> Sequence[str]: ...


@dataclass(frozen=True)
class MDPRolloutModel:
    """``model`` with ``rollout_action(s) = argmax_a Q_MDP[a, s]`` (for ``RolloutPolicy.MODEL``)."""

    model: TabularLike
    q_mdp: FloatArray  #: (A, S)

    @classmethod
    def from_model(
        cls, model: TabularLike, tolerance: float = 1e-6, max_iterations: int = 10_000
    ) -> MDPRolloutModel:
        return cls(model, mdp_q_values(model, tolerance, max_iterations))

    @property
    def discount(self) -> float:
        return self.model.discount

    @property
    def n_actions(self) -> int:
        return self.model.n_actions

    @property
    def n_observations(self) -> int:
        return self.model.n_observations

    def step(self, state: int, action: int, rng: np.random.Generator) -> Step[int]:
        return self.model.step(state, action, rng)

    def is_terminal(self, state: int) -> bool:
        return self.model.is_terminal(state)

    def action_names(self) -> Sequence[str]:
        return self.model.action_names()

    def observation_names(self) -> Sequence[str]:
        return self.model.observation_names()

    def rollout_action(self, state: int, rng: np.random.Generator) -> int:
        return int(np.argmax(self.q_mdp[:, state]))

    def compiled_model(self) -> CompiledModel:
        """This model for the compiled POMCP backend, the MDP-greedy action as its rollout
        policy (same steps, same draws as :meth:`step`)."""
        from sapomdp.solvers.tabular_compiled import tabular_compiled_model  # lazy: numba

        tables: TabularModel
        if isinstance(self.model, TabularPOMDP | SparseTabularPOMDP):
            tables = self.model
        elif isinstance(self.model, HasSparseForm):
            tables = self.model.to_sparse()
        else:
            raise TypeError(f"{type(self.model).__name__} has no tabular form to compile")
        return tabular_compiled_model(tables, np.argmax(self.q_mdp, axis=0))
