"""The loop's belief filter: the prior, the likelihoods and the exact update, as one part.

:class:`BeliefFilter` is the updater object of POMDPs.jl (``initialize_belief`` /
``update``) for the goal belief: :meth:`~BeliefFilter.initial` is the prior at a position,
:meth:`~BeliefFilter.update` the step with a key (or no input),
:meth:`~BeliefFilter.update_direction` the step with a continuous command.
:func:`make_belief_filter` reads the configuration once; :func:`sapomdp.assembly.build` makes
the filter, and the loop (:class:`~sapomdp.autonomy.loop.SharedControlLoop`) and the bench's
in-model episodes use that same one.

The goal points are the belief's (``GoalBelief.positions``), not the filter's: a belief with
other positions (:meth:`~BeliefFilter.with_goals`) is updated against those from the next step
on, so the goal set can change between steps without another filter.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from sapomdp.autonomy.belief import GoalBelief, GoalBeliefUpdater
from sapomdp.autonomy.direction_likelihood import (
    RANDOM_DIRECTION_LOG_DENSITY,
    DirectionLikelihood,
)
from sapomdp.autonomy.geometry import FloatArray
from sapomdp.autonomy.likelihood import IntentLikelihood, ProgressLikelihood, SeedLikelihood
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.config import Likelihood, Prior, SAConfig
from sapomdp.core.belief import CategoricalBelief


def make_likelihood(config: SAConfig, model: SharedAutonomyPOMDP) -> IntentLikelihood:
    """The intent likelihood ``config.belief.likelihood`` names, at temperature β."""
    beta = config.belief.temperature
    if config.belief.likelihood is Likelihood.SEED:
        return SeedLikelihood(beta)
    return ProgressLikelihood(beta, model.step_size, model.directions)


def initial_goal_belief(config: SAConfig) -> CategoricalBelief:
    """The prior over goals: ``default_goal_prior`` on the default goal, or uniform."""
    names = list(config.object_names)
    n = len(names)
    if config.model.prior is Prior.UNIFORM or n == 1:
        return CategoricalBelief.uniform(n)
    probs = np.full(n, (1.0 - config.model.default_goal_prior) / (n - 1))
    probs[names.index(config.scene.default_goal)] = config.model.default_goal_prior
    return CategoricalBelief.from_probs(probs)


@dataclass(frozen=True)
class BeliefFilter:
    """The exact goal-belief filter of a run.

    Attributes:
        updater: the Bayes update with the intent likelihood, the grasp request's evidence
            and the silence model (:class:`~sapomdp.autonomy.belief.GoalBeliefUpdater`).
        goal_prior: the prior over goals.
        names: the goals' names, in the model's order.
        goal_points: the goal points of the prior belief, (N, 3), m, workspace frame.
        inconsistency_prior: prior probability of the inconsistent operator mode (0 with the
            ``seed`` likelihood, which has no modes).
        direction_likelihood: scores a continuous command's direction (``None``: the
            ``seed`` likelihood, which scores the achieved motion as for a key).
        fast_switch_prior: prior probability of the fast switch regime (``None``: one
            regime, the model's switch rate).
    """

    updater: GoalBeliefUpdater
    goal_prior: CategoricalBelief
    names: tuple[str, ...]
    goal_points: FloatArray
    inconsistency_prior: float
    direction_likelihood: DirectionLikelihood | None
    fast_switch_prior: float | None = None

    def initial(self, ee: FloatArray) -> GoalBelief:
        """The prior at the end-effector position ``ee`` (m): under reactive or adaptive
        silence its history starts there."""
        return GoalBelief.from_prior(
            ee,
            self.goal_prior,
            self.names,
            self.goal_points,
            self.inconsistency_prior,
            self.updater.silence,
            self.fast_switch_prior,
        )

    def update(self, belief: GoalBelief, ee_after: FloatArray, operator_input: int) -> GoalBelief:
        """The belief after a step to the achieved ``ee_after`` (m) with the input index
        ``operator_input`` (0 = none; :meth:`GoalBeliefUpdater.update`)."""
        return self.updater.update(belief, ee_after, operator_input)

    def update_direction(
        self,
        belief: GoalBelief,
        ee_after: FloatArray,
        operator_input: int,
        direction: FloatArray,
        fraction: float,
    ) -> GoalBelief:
        """The belief after a step to ``ee_after`` (m) with a continuous command along the
        unit ``direction`` for ``fraction`` of a step (its nearest key ``operator_input``
        times the silence model). With the ``seed`` likelihood the achieved motion is
        scored as for the key.

        Under adaptive silence a stick pushed out of its deadband is one press until it is
        released, whichever way it turns meanwhile (:meth:`_held_stick`): only its first step
        is a decision about *when* to press, so only that step carries the silence model's
        factor. Its later steps are evidence through their direction alone, about the goal
        and, as any evidence is, about the kinds whose goal beliefs predict it. (Scoring
        every step of the hold with the reactive kind's "pressing means the robot is not
        heading to my goal" made a stick held toward the goal the robot already heads to
        evidence *against* that goal.)"""
        if self.direction_likelihood is None:
            return self.updater.update(belief, ee_after, operator_input)
        loglik = self.direction_likelihood.log_likelihood(
            belief.ee, direction, fraction, belief.positions
        )
        held = self._held_stick(belief)
        silence = None if held else self.updater.silence_factors(belief, operator_input)
        updated = self.updater.update_with_evidence(
            belief, ee_after, loglik, RANDOM_DIRECTION_LOG_DENSITY, silence
        )
        silence_model = self.updater.silence
        if held and silence_model is not None:
            # the press goes on (whichever key is nearest now) until the stick is released
            return dataclasses.replace(
                updated, held_key=belief.held_key, hold_left=silence_model.hold_steps - 1
            )
        return self.updater.with_hold(belief, updated, operator_input)

    def _held_stick(self, belief: GoalBelief) -> bool:
        """A continuous command now continues the press of the step before (adaptive
        silence with a hold, a press held at ``belief``)."""
        silence = self.updater.silence
        return (
            silence is not None
            and silence.adaptive
            and belief.held_key not in (0, self.updater.grasp_input)
            and belief.hold_left > 0
        )

    def unchanged(self, belief: GoalBelief, ee: FloatArray) -> GoalBelief:
        """``belief``'s probabilities at the position ``ee`` (m), with the silence history of
        a robot at rest there: the step before the operator's first input, when there is
        nothing to learn from."""
        silence = self.updater.silence
        history = None if silence is None else silence.initial_history(ee)
        return dataclasses.replace(belief, ee=np.asarray(ee, np.float64), history=history)

    @staticmethod
    def with_goals(belief: GoalBelief, goal_points: FloatArray) -> GoalBelief:
        """``belief`` over the same goals at new goal points (N, 3), m: the next update scores
        the input against these."""
        points = np.asarray(goal_points, dtype=np.float64)
        if points.shape != belief.positions.shape:
            raise ValueError(
                f"goal points of shape {points.shape}; the belief has {belief.positions.shape}"
            )
        return dataclasses.replace(belief, positions=points)


def make_belief_filter(config: SAConfig, model: SharedAutonomyPOMDP) -> BeliefFilter:
    """The filter of ``config.belief`` for ``model``: its likelihood, goal-switch probability
    (and a fast one, ``belief.fast_switch_probability``), grasp request and silence model (the
    planner's: the model and the filter share it)."""
    uses_modes = config.belief.likelihood is Likelihood.PROGRESS
    fast = config.belief.fast_switch_probability
    updater = GoalBeliefUpdater(
        make_likelihood(config, model),
        config.model.goal_switch_probability,
        n_keys=len(model.directions) - 1,
        grasp_input=model.grasp,
        grasp_threshold=model.goal_threshold,
        silence=model.silence,
        fast_switch_probability=fast,
    )
    return BeliefFilter(
        updater=updater,
        goal_prior=initial_goal_belief(config),
        names=config.object_names,
        goal_points=model.environment.goals,
        inconsistency_prior=config.belief.inconsistency_prior if uses_modes else 0.0,
        direction_likelihood=(
            DirectionLikelihood(config.belief.temperature, model.step_size, config.scene.space)
            if uses_modes
            else None
        ),
        fast_switch_prior=config.belief.fast_switch_prior if fast > 0.0 else None,
    )
