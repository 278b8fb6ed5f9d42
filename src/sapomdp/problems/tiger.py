"""The Tiger problem (Kaelbling, Littman & Cassandra 1998).

States ``tiger-left, tiger-right``; actions ``listen, open-left, open-right``; observations
``tiger-left, tiger-right`` (the side the tiger was heard on). Listening costs 1 and is correct with
probability ``listen_accuracy``; opening the tiger's door costs 100, the other door pays 10, and
opening resets the problem (tiger placed uniformly, observation uninformative). With γ = 0.95 the
optimal value at the uniform belief is ≈ 19.37.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from sapomdp.core.pomdp import Step
from sapomdp.core.tabular import TabularPOMDP

if TYPE_CHECKING:
    from sapomdp.compiled.model import CompiledModel

LISTEN, OPEN_LEFT, OPEN_RIGHT = 0, 1, 2
TIGER_LEFT, TIGER_RIGHT = 0, 1
STATE_NAMES = ("tiger-left", "tiger-right")
ACTION_NAMES = ("listen", "open-left", "open-right")


@dataclass(frozen=True)
class Tiger:
    """Generative Tiger; states are ``0`` (tiger left) and ``1`` (tiger right). Rewards per step."""

    listen_accuracy: float = 0.85
    listen_reward: float = -1.0
    tiger_reward: float = -100.0
    treasure_reward: float = 10.0
    discount: float = 0.95

    @property
    def n_actions(self) -> int:
        return 3

    @property
    def n_observations(self) -> int:
        return 2

    def step(self, state: int, action: int, rng: np.random.Generator) -> Step[int]:
        if action == LISTEN:
            correct = rng.random() < self.listen_accuracy
            return Step(state, state if correct else 1 - state, self.listen_reward, False)
        opened_tiger = (action == OPEN_LEFT) == (state == TIGER_LEFT)
        reward = self.tiger_reward if opened_tiger else self.treasure_reward
        return Step(int(rng.integers(2)), int(rng.integers(2)), reward, False)

    def is_terminal(self, state: int) -> bool:
        return False

    def action_names(self) -> Sequence[str]:
        return ACTION_NAMES

    def observation_names(self) -> Sequence[str]:
        return STATE_NAMES

    def compiled_model(self) -> CompiledModel:
        """This model for the compiled POMCP backend (same step, same draws)."""
        from sapomdp.problems.tiger_compiled import tiger_compiled_model  # lazy: numba

        return tiger_compiled_model(
            self.listen_accuracy,
            self.listen_reward,
            self.tiger_reward,
            self.treasure_reward,
            self.discount,
        )

    def to_tabular(self) -> TabularPOMDP:
        p = self.listen_accuracy
        uniform = np.full((2, 2), 0.5)
        T = np.stack([np.eye(2), uniform, uniform])
        O = np.stack([np.array([[p, 1 - p], [1 - p, p]]), uniform, uniform])
        hit, miss = self.tiger_reward, self.treasure_reward
        R = np.array([[self.listen_reward] * 2, [hit, miss], [miss, hit]])
        return TabularPOMDP.from_arrays(
            T,
            O,
            R,
            self.discount,
            state_labels=STATE_NAMES,
            action_labels=ACTION_NAMES,
            observation_labels=STATE_NAMES,
        )
