"""One seeded closed-loop episode with the simulated operator, scored by the SAPOMDP reward."""

from __future__ import annotations

import numpy as np

from sapomdp.assembly import build
from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.geometry import distances
from sapomdp.autonomy.loop import SharedControlLoop
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.autonomy.operators import SimulatedOperator
from sapomdp.autonomy.planners import PolicyFactory


def step_reward(
    model: SharedAutonomyPOMDP,
    before: np.ndarray,
    after: np.ndarray,
    goal: int,
    grasped: int | None = None,
) -> float:
    """The SAPOMDP reward of a realised step from ``before`` to ``after`` (m) toward the
    operator's true goal ``goal`` (index), or of grasping object ``grasped``."""
    r = model.rewards
    if grasped is not None:
        return r.goal_reward if grasped == goal else -r.wrong_goal_penalty
    g = model.environment.goals[goal]
    return r.progress_reward * float(distances(before, g) - distances(after, g)) - r.step_cost


def _build_loop(
    config: SAConfig, factory: PolicyFactory
) -> tuple[SharedControlLoop, SimulatedOperator, np.random.Generator]:
    """The episode's loop (model, policy from ``factory``, arm), operator and operator
    generator, built by :func:`sapomdp.assembly.build` (the streams of every run). The caller
    closes ``loop.arm``."""
    run = build(config, policy_factory=factory)
    try:
        loop = run.loop()
    except BaseException:
        run.close()
        raise
    return loop, run.operator, run.streams.operator_rng()


def closed_loop_episode(config: SAConfig, factory: PolicyFactory) -> dict[str, float]:
    """One episode as :func:`~sapomdp.autonomy.episode.run_episode` runs it (same seeds), with
    the policy from ``factory``; returns the discounted ``return``, ``success`` (1.0 or 0.0)
    and ``steps``."""
    loop, operator, operator_rng = _build_loop(config, factory)
    model = loop.model
    total, discount, steps, grasped = 0.0, 1.0, 0, None
    try:
        for t in range(config.episode.max_steps):
            before = loop.ee_position
            goal = operator.goal_at(t)
            record = loop.step(operator.act(t, before, operator_rng), true_goal=goal)
            after = np.asarray(record.ee_position)
            total += discount * step_reward(model, before, after, goal, loop.grasping)
            discount *= model.discount
            steps, grasped = t + 1, record.grasp
            if loop.finished:
                break
    finally:
        loop.arm.close()
    success = grasped == config.object_names[operator.goal_at(steps)]
    return {"return": total, "success": float(success), "steps": float(steps)}
