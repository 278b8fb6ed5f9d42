"""Closed-loop simulation of a policy on a generative POMDP, recorded as an immutable history
(after POMDPs.jl's ``HistoryRecorder``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Generic, Protocol, TypeVar

import numpy as np

from sapomdp.core.policy import Policy
from sapomdp.core.pomdp import GenerativePOMDP, SamplableBelief

StateT = TypeVar("StateT")
BeliefT = TypeVar("BeliefT")


class Updater(Protocol[BeliefT]):
    """A belief filter: ``update(belief, action, observation) -> belief`` (never in place)."""

    def update(self, belief: BeliefT, action: int, observation: int) -> BeliefT: ...


@dataclass(frozen=True)
class StepRecord(Generic[StateT, BeliefT]):
    """One step: in ``state`` with ``belief`` the policy chose ``action``; the model returned
    ``next_state``, ``observation`` and ``reward`` (model units)."""

    t: int
    state: StateT
    belief: BeliefT
    action: int
    observation: int
    reward: float
    next_state: StateT
    terminal: bool
    info: dict[str, Any]


@dataclass(frozen=True)
class History(Generic[StateT, BeliefT]):
    """The steps of one episode, the discount they are scored with and the true start state."""

    steps: tuple[StepRecord[StateT, BeliefT], ...]
    discount: float
    initial_state: StateT

    @property
    def discounted_return(self) -> float:
        """``Σ_t γ^t r_t``."""
        return float(sum(self.discount**s.t * s.reward for s in self.steps))

    @property
    def undiscounted_return(self) -> float:
        return float(sum(s.reward for s in self.steps))

    def __len__(self) -> int:
        return len(self.steps)


@dataclass(frozen=True)
class HistoryRecorder:
    """Runs episodes of at most ``max_steps`` steps (stopping early at a terminal state)."""

    max_steps: int

    def simulate(
        self,
        model: GenerativePOMDP[StateT],
        policy: Policy[BeliefT],
        updater: Updater[BeliefT],
        initial_belief: BeliefT,
        rng: np.random.Generator,
        initial_state: StateT | None = None,
    ) -> History[StateT, BeliefT]:
        """One episode. The true initial state is ``initial_state`` or, if ``None``, drawn from
        ``initial_belief`` (which must then be samplable) with ``rng``; every other random choice
        (the model's, and the policy's if it draws from the same generator) uses ``rng`` too."""
        if initial_state is None:
            if not isinstance(initial_belief, SamplableBelief):
                raise TypeError("give initial_state, or a belief with sample(rng)")
            state: StateT = initial_belief.sample(rng)
        else:
            state = initial_state
        start, belief = state, initial_belief
        steps: list[StepRecord[StateT, BeliefT]] = []
        for t in range(self.max_steps):
            if model.is_terminal(state):
                break
            action, info = policy.action_info(belief)
            out = model.step(state, action, rng)
            steps.append(
                StepRecord(
                    t,
                    state,
                    belief,
                    action,
                    out.observation,
                    out.reward,
                    out.next_state,
                    out.terminal,
                    info,
                )
            )
            if out.terminal:
                break
            belief = updater.update(belief, action, out.observation)
            state = out.next_state
        return History(tuple(steps), model.discount, start)


def simulate(
    model: GenerativePOMDP[StateT],
    policy: Policy[BeliefT],
    updater: Updater[BeliefT],
    initial_belief: BeliefT,
    rng: np.random.Generator,
    max_steps: int,
) -> History[StateT, BeliefT]:
    """``HistoryRecorder(max_steps).simulate(model, policy, updater, initial_belief, rng)``."""
    return HistoryRecorder(max_steps).simulate(model, policy, updater, initial_belief, rng)
