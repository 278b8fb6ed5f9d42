"""One episode in the planner's own model: what POMCP maximises, free of the arm's dynamics."""

from __future__ import annotations

import numpy as np

from sapomdp.autonomy.belief import GoalBelief
from sapomdp.autonomy.belief_filter import BeliefFilter, make_belief_filter
from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.planners import PolicyFactory
from sapomdp.core.policy import Policy


def build_model_run(
    config: SAConfig, factory: PolicyFactory, seed: int
) -> tuple[SharedAutonomyPOMDP, Policy[GoalBelief], BeliefFilter]:
    """The model of ``config``, the policy ``factory`` makes with ``seed`` and the belief
    filter — the loop's (:func:`~sapomdp.autonomy.belief_filter.make_belief_filter`, as
    :func:`sapomdp.assembly.build` makes it)."""
    model = SharedAutonomyPOMDP.from_config(config)
    policy, _ = factory(config, model, seed)
    return model, policy, make_belief_filter(config, model)


def model_episode(
    config: SAConfig, factory: PolicyFactory, seed: int, horizon: int
) -> dict[str, float]:
    """One episode *in the planner's own model*: the goal (and under adaptive silence the
    operator's kind) drawn from the prior, the operator's keys and the arm's motion sampled by
    :meth:`SharedAutonomyPOMDP.step`, the loop's belief filter updated from them. Returns the
    discounted return over at most ``horizon`` steps — the quantity POMCP maximises
    (γ^horizon makes the rest negligible) — as ``model_return``."""
    model, policy, belief_filter = build_model_run(config, factory, seed)
    env = np.random.default_rng(np.random.SeedSequence([seed, 1]))
    belief = belief_filter.initial(np.asarray(config.scene.ee_start, dtype=np.float64))
    state = belief.sample(env)
    total, discount = 0.0, 1.0
    for _ in range(horizon):
        step = model.step(state, policy.action(belief), env)
        total += discount * step.reward
        discount *= model.discount
        if step.terminal:
            break
        belief = belief_filter.update(belief, step.next_state.ee, step.observation)
        state = step.next_state
    return {"model_return": total}
