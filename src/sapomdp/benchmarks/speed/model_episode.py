"""One episode in the planner's own model: what POMCP maximises, free of the arm's dynamics."""

from __future__ import annotations

import numpy as np

from sapomdp.autonomy.belief import GoalBelief, GoalBeliefUpdater
from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.loop import initial_goal_belief, make_likelihood
from sapomdp.autonomy.model import SAState, SharedAutonomyPOMDP
from sapomdp.benchmarks.speed.policy_factory import PolicyFactory
from sapomdp.core.policy import Policy


def _build_model_run(
    config: SAConfig, factory: PolicyFactory, seed: int
) -> tuple[SharedAutonomyPOMDP, Policy[GoalBelief], GoalBeliefUpdater]:
    """The model of ``config``, the policy ``factory`` makes with ``seed`` and the exact goal
    belief's updater."""
    model = SharedAutonomyPOMDP.from_config(config)
    policy, _ = factory(config, model, seed)
    updater = GoalBeliefUpdater(
        make_likelihood(config, model),
        config.model.goal_switch_probability,
        n_keys=len(model.directions) - 1,
        grasp_input=model.grasp,
        grasp_threshold=model.goal_threshold,
    )
    return model, policy, updater


def model_episode(
    config: SAConfig, factory: PolicyFactory, seed: int, horizon: int
) -> dict[str, float]:
    """One episode *in the planner's own model*: the goal drawn from the prior, the operator's
    keys and the arm's motion sampled by :meth:`SharedAutonomyPOMDP.step`, the exact belief
    updated from them. Returns the discounted return over at most ``horizon`` steps — the
    quantity POMCP maximises (γ^horizon makes the rest negligible) — as ``model_return``."""
    model, policy, updater = _build_model_run(config, factory, seed)
    env = np.random.default_rng(np.random.SeedSequence([seed, 1]))
    prior = initial_goal_belief(config)
    state = SAState(np.asarray(config.scene.ee_start, dtype=np.float64), prior.sample(env))
    belief = GoalBelief.from_prior(
        state.ee, prior, config.object_names, model.environment.goals,
        config.belief.inconsistency_prior,
    )  # fmt: skip
    total, discount = 0.0, 1.0
    for _ in range(horizon):
        step = model.step(state, policy.action(belief), env)
        total += discount * step.reward
        discount *= model.discount
        if step.terminal:
            break
        belief = updater.update(belief, step.next_state.ee, step.observation)
        state = step.next_state
    return {"model_return": total}
