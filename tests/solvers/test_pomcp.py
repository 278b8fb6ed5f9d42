from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pytest

from sapomdp.core.belief import CategoricalBelief
from sapomdp.core.policy import NoDecision
from sapomdp.core.pomdp import Step
from sapomdp.solvers.pomcp import POMCPSolver, RolloutPolicy

LISTEN, OPEN_LEFT, OPEN_RIGHT = 0, 1, 2


@dataclass(frozen=True)
class TinyTiger:
    """Tiger (Kaelbling et al. 1998) written out for the test: listen first is optimal."""

    discount: float = 0.95
    n_actions: int = 3
    n_observations: int = 2

    def step(self, state: int, action: int, rng: np.random.Generator) -> Step[int]:
        if action == LISTEN:
            obs = state if rng.random() < 0.85 else 1 - state
            return Step(state, obs, -1.0, False)
        opened = 0 if action == OPEN_LEFT else 1
        reward = -100.0 if opened == state else 10.0
        return Step(int(rng.integers(2)), int(rng.integers(2)), reward, False)

    def is_terminal(self, state: int) -> bool:
        return False

    def action_names(self) -> Sequence[str]:
        return ("listen", "open-left", "open-right")

    def observation_names(self) -> Sequence[str]:
        return ("hear-left", "hear-right")


@dataclass(frozen=True)
class Terminal(TinyTiger):
    def is_terminal(self, state: int) -> bool:
        return True


def test_pomcp_listens_at_uniform_belief_and_opens_when_sure() -> None:
    solver = POMCPSolver(
        max_simulations=3000,
        max_depth=20,
        exploration_constant=100.0,
        rollout=RolloutPolicy.RANDOM,
        seed=1,
    )
    planner = solver.solve(TinyTiger())
    action, info = planner.action_info(CategoricalBelief.uniform(2))
    assert action == LISTEN
    assert sum(info["visits"]) == 3000 and info["simulations"] == 3000
    assert len(info["q_values"]) == 3
    sure_left = CategoricalBelief.from_probs([0.999, 0.001])  # tiger behind the left door
    q = planner.action_info(sure_left)[1]["q_values"]
    assert q[OPEN_RIGHT] > q[OPEN_LEFT] + 50


def test_pomcp_is_deterministic_for_a_seed() -> None:
    def run() -> tuple[int, list[int]]:
        planner = POMCPSolver(max_simulations=500, rollout=RolloutPolicy.RANDOM, seed=7).solve(
            TinyTiger()
        )
        action, info = planner.action_info(CategoricalBelief.uniform(2))
        return action, info["visits"]

    assert run() == run()


def test_pomcp_does_not_mutate_the_belief() -> None:
    belief = CategoricalBelief.from_probs([0.3, 0.7])
    before = belief.log_probs.copy()
    POMCPSolver(max_simulations=200, rollout=RolloutPolicy.RANDOM).solve(TinyTiger()).action(belief)
    np.testing.assert_array_equal(belief.log_probs, before)


def test_no_decision_from_terminal_root_says_what_to_do() -> None:
    planner = POMCPSolver(max_simulations=10, rollout=RolloutPolicy.RANDOM).solve(Terminal())
    with pytest.raises(NoDecision, match="raise max_simulations"):
        planner.action(CategoricalBelief.uniform(2))


def test_model_rollout_requires_rollout_action() -> None:
    with pytest.raises(ValueError, match="rollout='random'"):
        POMCPSolver(rollout=RolloutPolicy.MODEL).solve(TinyTiger())


def test_effective_depth_uses_the_discount_horizon() -> None:
    assert POMCPSolver(max_depth=100, horizon_epsilon=1e-3).effective_depth(0.7) == 20
    assert POMCPSolver(max_depth=10).effective_depth(0.99) == 10
