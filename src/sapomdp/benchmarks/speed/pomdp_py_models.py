"""The shared-autonomy POMDP as a pomdp-py agent, for the speed benchmark's reference planner.

pomdp-py samples a transition, an observation and a reward from three separate models; our model
samples them jointly (the operator's key both is the observation and moves the arm). The
transition model therefore runs :meth:`SharedAutonomyPOMDP.step` and carries the sampled key and
reward on the next state, from which the observation and reward models read them — the same
generative model, one call per step. Terminal states are absorbing with zero reward (pomdp-py's
POMCP has no notion of terminal states). Rollouts use the same greedy-to-the-state's-goal policy
as sapomdp's POMCP.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pomdp_py

from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.model import SAState, SharedAutonomyPOMDP


class SAStatePP(pomdp_py.State):
    """``(ee, goal, terminal)``; ``key`` and ``reward`` are what the step into it sampled."""

    def __init__(
        self, ee: np.ndarray, goal: int, terminal: bool, key: int = 0, reward: float = 0.0
    ) -> None:
        self.ee = ee
        self.goal = goal
        self.terminal = terminal
        self.key = key
        self.reward = reward

    def __hash__(self) -> int:
        return hash((self.ee.tobytes(), self.goal, self.terminal))

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, SAStatePP)
            and self.goal == other.goal
            and self.terminal == other.terminal
            and bool(np.array_equal(self.ee, other.ee))
        )


class IndexAction(pomdp_py.Action):
    def __init__(self, index: int) -> None:
        self.index = index

    def __hash__(self) -> int:
        return self.index

    def __eq__(self, other: object) -> bool:
        return isinstance(other, IndexAction) and self.index == other.index


class IndexObservation(pomdp_py.Observation):
    def __init__(self, index: int) -> None:
        self.index = index

    def __hash__(self) -> int:
        return self.index

    def __eq__(self, other: object) -> bool:
        return isinstance(other, IndexObservation) and self.index == other.index


class _Transition(pomdp_py.TransitionModel):
    def __init__(self, model: SharedAutonomyPOMDP, rng: np.random.Generator) -> None:
        self.model = model
        self.rng = rng

    def sample(self, state: SAStatePP, action: IndexAction) -> SAStatePP:
        if state.terminal:
            return SAStatePP(state.ee, state.goal, True)
        step = self.model.step(SAState(state.ee, state.goal), action.index, self.rng)
        nxt = step.next_state
        return SAStatePP(nxt.ee, nxt.goal, step.terminal, step.observation, step.reward)


class _Observation(pomdp_py.ObservationModel):
    def __init__(self, n_observations: int) -> None:
        self.observations = [IndexObservation(i) for i in range(n_observations)]

    def sample(self, next_state: SAStatePP, action: IndexAction) -> IndexObservation:
        return self.observations[next_state.key]

    def get_all_observations(self) -> list[IndexObservation]:
        return self.observations


class _Reward(pomdp_py.RewardModel):
    def sample(self, state: SAStatePP, action: IndexAction, next_state: SAStatePP) -> float:
        return next_state.reward


class _GreedyRollout(pomdp_py.RolloutPolicy):
    def __init__(self, model: SharedAutonomyPOMDP) -> None:
        self.model = model
        self.actions = [IndexAction(i) for i in range(model.n_actions)]

    def rollout(self, state: SAStatePP, history: Any = None) -> IndexAction:
        # the model's rollout (grasp at the goal, else greedy), as sapomdp's POMCP rolls out
        return self.actions[self.model.greedy_rollout_action(state.ee, state.goal)]

    def sample(self, state: SAStatePP) -> IndexAction:
        return self.rollout(state)

    def get_all_actions(self, state: Any = None, history: Any = None) -> list[IndexAction]:
        return self.actions


def particles(belief: GoalBelief, n: int, rng: np.random.Generator) -> pomdp_py.Particles:
    """``n`` states drawn from the exact belief (the position is known; goals are sampled;
    no state is terminal: episodes end with the grasp transition)."""
    goals = rng.choice(len(belief.probs), size=n, p=belief.probs)
    return pomdp_py.Particles([SAStatePP(belief.ee, int(g), False) for g in goals])


class PomdpPyPOMCPPolicy:
    """pomdp-py's POMCP planning from our exact belief (as particles) at every decision, with
    a fresh tree each time (as sapomdp's POMCP does). A :class:`~sapomdp.core.policy.Policy`.

    Args:
        model: the SAPOMDP.
        max_depth: search depth, steps.
        exploration_constant: UCB1 constant.
        num_sims: simulations per decision (``-1``: use ``planning_time``).
        planning_time: seconds per decision (``-1``: use ``num_sims``).
        n_particles: particles drawn from the exact belief per decision.
        seed: seeds the generative model's and the particle draws' generator (pomdp-py's own
            tie-breaking uses Python's ``random``, seeded here too).
    """

    def __init__(
        self,
        model: SharedAutonomyPOMDP,
        *,
        max_depth: int,
        exploration_constant: float,
        num_sims: int = -1,
        planning_time: float = -1.0,
        n_particles: int = 1000,
        seed: int = 0,
    ) -> None:
        import random

        random.seed(seed)
        self.model = model
        self.rng = np.random.default_rng(seed)
        self.n_particles = n_particles
        self.rollout = _GreedyRollout(model)
        self.agent = pomdp_py.Agent(
            particles_placeholder(),
            self.rollout,
            _Transition(model, self.rng),
            _Observation(model.n_observations),
            _Reward(),
        )
        self.planner = pomdp_py.POMCP(
            max_depth=max_depth,
            discount_factor=model.discount,
            num_sims=num_sims,
            planning_time=planning_time,
            exploration_const=exploration_constant,
            rollout_policy=self.rollout,
            show_progress=False,
        )

    def action(self, belief: GoalBelief) -> int:
        return self.action_info(belief)[0]

    def action_info(self, belief: GoalBelief) -> tuple[int, dict[str, Any]]:
        self.agent.set_belief(particles(belief, self.n_particles, self.rng), prior=True)
        self.agent.tree = None
        action = self.planner.plan(self.agent)
        return int(action.index), {"simulations": int(self.planner.last_num_sims)}


def particles_placeholder() -> pomdp_py.Particles:
    """An empty particle set, replaced by :meth:`PomdpPyPOMCPPolicy.action_info`."""
    return pomdp_py.Particles([])
