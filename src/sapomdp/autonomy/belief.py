"""The robot's belief over the operator's goal (§III-A, §III-C).

The end-effector position is fully observed, so the belief is *mixed-observability*: the known
position plus an exact categorical distribution over goals, the paper's
``b = {(id_i, name_i, p_i, π_i)}``. The loop owns it; planners only read and sample it.

Alongside the goal the filter tracks whether the operator is *consistent* (inputs follow the
intent likelihood) or *inconsistent* (keys at random). Random keys are far better explained by
the second hypothesis, so they leave the goal marginal near the prior instead of letting chance
runs of keys sharpen it — the paper's "if the inputs are inconsistent, the belief remains broad".

Under reactive silence (:mod:`sapomdp.autonomy.silence`) the belief also keeps the positions the
operator's reaction depends on (``history``) and every step, with or without input, is evidence.
Under adaptive silence a third mode, ``REACTIVE``, is the consistent operator who presses when
the robot does not go their way; ``CONSISTENT`` is then the open-loop presser and
``INCONSISTENT`` presses random keys at the open-loop rate: the filter infers the operator's
kind with the goal. A key repeated while it is held (``ReactiveSilence.hold_steps``) is one
press: it is evidence about the goal but leaves each mode's probability where it was.

With a second goal-switch rate (``belief.fast_switch_probability``) the filter also tracks at
which of two rates the operator changes goals (``switch_regimes = 2``): the joint's rows are
the modes under the model's rate, then the same modes under the fast one, each block predicted
with its own rate. The regime is fixed for an episode, so its probability moves only by how
well each block predicted the inputs: an operator who keeps to a goal makes the slow regime
likely (the belief can then concentrate as under that rate alone), one whose keys turn away
from a goal the belief held makes the fast one likely (and the prior erodes faster).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from sapomdp.autonomy.geometry import FloatArray
from sapomdp.autonomy.likelihood import IntentLikelihood, grasp_request_log_likelihood
from sapomdp.autonomy.model import SAState
from sapomdp.autonomy.silence import ReactiveSilence
from sapomdp.core.belief import CategoricalBelief, log_normalize

#: operator modes, the rows of ``log_joint``; under adaptive silence ``CONSISTENT`` is the
#: open-loop presser and ``REACTIVE`` the reactive one
CONSISTENT, INCONSISTENT, REACTIVE = 0, 1, 2
_NO_MASS_PEAK = -1e300  #: stand-in maximum of an all −inf row in the prediction step
_LOGADDEXP_MAX_GOALS = 256  #: prediction with np.logaddexp up to this many goals


class GoalEntry(NamedTuple):
    """One row of the paper's belief: id, name, position (m, workspace frame), probability."""

    id: int
    name: str
    position: tuple[float, float, float]
    probability: float


@dataclass(frozen=True)
class GoalBelief:
    """Known end-effector position ``ee`` (m) and an exact joint belief over
    (operator mode × goal), log-probabilities of shape (2, N) — consistent, inconsistent — or
    (3, N) under adaptive silence (open-loop, inconsistent, reactive); with two switch regimes
    (module docstring) those rows under the slow rate, then under the fast one (4 or 6, N).
    ``history``: under reactive or adaptive silence the positions before ``ee``, oldest first
    (H, 3), m; else ``None``. ``held_key``, ``hold_left``: under adaptive silence the key of
    the press still being held and for how many more steps its repeats are the same press
    (0, 0: none). ``switch_regimes``: 1, or 2 with a fast switch rate."""

    ee: FloatArray
    log_joint: FloatArray
    names: tuple[str, ...]
    positions: FloatArray
    history: FloatArray | None = None
    held_key: int = 0
    hold_left: int = 0
    switch_regimes: int = 1

    @classmethod
    def from_prior(
        cls,
        ee: FloatArray,
        goal_prior: CategoricalBelief,
        names: tuple[str, ...],
        positions: FloatArray,
        inconsistency_prior: float = 0.0,
        silence: ReactiveSilence | None = None,
        fast_switch_prior: float | None = None,
    ) -> GoalBelief:
        """The prior at ``ee``; with a ``silence`` model the history starts at ``ee``. Under
        adaptive silence the modes' prior is ``(1 − ι)(1 − ρ)``, ``ι``, ``(1 − ι)ρ`` (``ι`` the
        inconsistency prior, ``ρ = silence.reactive_prior``). With ``fast_switch_prior`` ``φ``
        (two switch regimes) those weights times ``1 − φ``, then times ``φ``."""
        weights = [1.0 - inconsistency_prior, inconsistency_prior]
        if silence is not None and silence.adaptive:
            rho = silence.reactive_prior
            weights = [weights[0] * (1.0 - rho), inconsistency_prior, weights[0] * rho]
        regimes = 1
        if fast_switch_prior is not None:
            weights = [w * (1.0 - fast_switch_prior) for w in weights] + [
                w * fast_switch_prior for w in weights
            ]
            regimes = 2
        with np.errstate(divide="ignore"):
            mode = np.log(weights)
        ee = np.asarray(ee, np.float64)
        history = None if silence is None else silence.initial_history(ee)
        return cls(
            ee,
            mode[:, None] + goal_prior.log_probs,
            names,
            positions,
            history,
            switch_regimes=regimes,
        )

    @property
    def modes(self) -> int:
        """Operator modes per switch regime: 2, or 3 under adaptive silence."""
        return self.log_joint.shape[0] // self.switch_regimes

    def mode_rows(self, mode: int) -> FloatArray:
        """The rows of ``log_joint`` of operator mode ``mode`` (one per switch regime)."""
        return self.log_joint[mode :: self.modes]

    @functools.cached_property
    def goals(self) -> CategoricalBelief:
        """The marginal belief over goals."""
        return CategoricalBelief(self._goal_log_marginal)

    @functools.cached_property
    def _goal_log_marginal(self) -> FloatArray:
        """Log-marginal over goals (N,): the modes (and switch regimes) summed out."""
        return np.logaddexp.reduce(self.log_joint, axis=0)

    @property
    def adaptive(self) -> bool:
        """The joint has the adaptive filter's third (reactive) mode."""
        return self.modes > REACTIVE

    @property
    def p_inconsistent(self) -> float:
        return float(np.exp(np.logaddexp.reduce(self.mode_rows(INCONSISTENT).ravel())))

    @property
    def p_fast_switching(self) -> float:
        """Probability that the operator switches goals at the fast rate (0 with one rate)."""
        if self.switch_regimes == 1:
            return 0.0
        fast = np.logaddexp.reduce(self.log_joint[self.modes :].ravel())
        return float(np.exp(fast - np.logaddexp.reduce(self.log_joint.ravel())))

    @property
    def p_reactive(self) -> float:
        """Probability that the operator is the reactive kind (adaptive silence; else 0).

        The reactive mass relative to the whole joint's (which is 1 up to rounding), so that a
        kind the prior rules out gives exactly 0 or 1."""
        if not self.adaptive:
            return 0.0
        reactive = np.logaddexp.reduce(self.mode_rows(REACTIVE).ravel())
        return float(np.exp(reactive - np.logaddexp.reduce(self.log_joint.ravel())))

    @property
    def hidden_probs(self) -> FloatArray:
        """Probabilities over the planners' hidden index: the goal (N,), or under adaptive
        silence the goal with an open-loop operator (the consistent and inconsistent modes,
        whose presses are open-loop) then with a reactive one (2N,) — the compiled model's
        layout (:mod:`sapomdp.autonomy.compiled_dynamics`)."""
        if not self.adaptive:
            return self.goals.probs
        open_loop = np.logaddexp.reduce(
            np.concatenate([self.mode_rows(CONSISTENT), self.mode_rows(INCONSISTENT)]), axis=0
        )
        reactive = np.logaddexp.reduce(self.mode_rows(REACTIVE), axis=0)
        return np.exp(np.concatenate([open_loop, reactive]))

    def sample(self, rng: np.random.Generator) -> SAState:
        """A planner state: the goal (and under adaptive silence whether the operator is
        reactive) drawn from the belief, one draw from ``rng``."""
        if not self.adaptive:
            return SAState(self.ee, self.goals.sample(rng), self.history)
        n = self.log_joint.shape[1]
        index = int(rng.choice(2 * n, p=self.hidden_probs))
        return SAState(self.ee, index % n, self.history, index >= n)

    @property
    def known_state(self) -> FloatArray:
        """The observed part of the planner's state as one vector: ``ee``, then the history
        (the compiled model's layout, :mod:`sapomdp.autonomy.compiled_dynamics`)."""
        if self.history is None:
            return self.ee
        return np.concatenate([self.ee, self.history.ravel()])

    @property
    def probs(self) -> FloatArray:
        return self.goals.probs

    def entries(self) -> list[GoalEntry]:
        return [
            GoalEntry(i, name, (float(p[0]), float(p[1]), float(p[2])), float(pi))
            for i, (name, p, pi) in enumerate(
                zip(self.names, self.positions, self.goals.probs, strict=True)
            )
        ]

    def as_dict(self) -> dict[str, float]:
        return self.goals.as_dict(self.names)


@dataclass(frozen=True)
class GoalBeliefUpdater:
    """Exact Bayes filter: correct with the step's likelihood, then predict with the goal-switch
    probability ``ε`` within each mode (``b'(j) = (1−ε)b(j) + ε/(N−1)(1−b(j))``).

    The prediction keeps every goal at least ``ε/(N−1)`` likely, which is what lets a goal the
    evidence drove towards zero recover when the operator turns toward it. Under the
    inconsistent mode a pressed key has probability ``1/n_keys`` whatever the goal. A belief
    with two switch regimes predicts its fast block with ``fast_switch_probability``.
    """

    likelihood: IntentLikelihood
    switch_probability: float
    n_keys: int
    #: the fast regime's goal-switch probability per step (0: one regime)
    fast_switch_probability: float = 0.0
    #: the grasp request's input index (``None``: the model has none)
    grasp_input: int | None = None
    #: goal threshold of the grasp request's evidence, m (:func:`grasp_request_log_likelihood`)
    grasp_threshold: float = 0.0
    #: the reactive silence model (``None``: silence carries no evidence)
    silence: ReactiveSilence | None = None

    def update(self, belief: GoalBelief, ee_after: FloatArray, operator_input: int) -> GoalBelief:
        """Belief after a step from ``belief.ee`` to the achieved ``ee_after`` (m) with the
        operator's input index ``operator_input`` (0 = none). A grasp request is evidence for
        the object nearest the gripper (whatever the likelihood model); under the inconsistent
        mode it counts as a random key."""
        if operator_input == self.grasp_input:
            loglik = grasp_request_log_likelihood(belief.ee, belief.positions, self.grasp_threshold)
        else:
            loglik = self.likelihood.log_likelihood(
                belief.ee, ee_after, operator_input, belief.positions
            )
        random_key = -np.log(self.n_keys) if operator_input != 0 else 0.0
        silence = self.silence_factors(belief, operator_input)
        updated = self.update_with_evidence(belief, ee_after, loglik, random_key, silence)
        return self.with_hold(belief, updated, operator_input)

    def with_hold(self, before: GoalBelief, after: GoalBelief, operator_input: int) -> GoalBelief:
        """Under adaptive silence, ``after`` with the held press moved on; a repeat of the held
        key keeps each mode's probability of ``before`` (the goal evidence within each mode
        stays). Without adaptive silence ``after`` itself. A stick's first step out of its
        deadband comes here as its nearest key; its later steps are held by
        :meth:`BeliefFilter.update_direction` itself, whichever way it turns."""
        silence = self.silence
        if silence is None or not silence.adaptive:
            return after
        repeat = operator_input != 0 and operator_input == before.held_key and before.hold_left > 0
        log_joint = after.log_joint
        if repeat:
            with np.errstate(invalid="ignore"):  # a mode without mass (−inf) keeps none
                mass_before = np.logaddexp.reduce(before.log_joint, axis=1, keepdims=True)
                mass_after = np.logaddexp.reduce(after.log_joint, axis=1, keepdims=True)
                log_joint = np.where(
                    np.isfinite(mass_after), after.log_joint - mass_after + mass_before, -np.inf
                )
            held, left = operator_input, before.hold_left - 1
        elif operator_input not in (0, self.grasp_input):
            held, left = operator_input, silence.hold_steps - 1
        else:
            held, left = 0, 0
        return dataclasses.replace(after, log_joint=log_joint, held_key=held, hold_left=left)

    def silence_factors(self, belief: GoalBelief, operator_input: int) -> FloatArray | None:
        """The silence model's log-factor of a step with ``operator_input`` (0 = none, anything
        else a press) at ``belief``: under reactive silence (N,) for every mode — an
        inconsistent operator presses random keys, but when a reactive one would; under
        adaptive silence (3, N), per mode (:mod:`sapomdp.autonomy.silence`); ``None`` under
        ``ignore``."""
        if self.silence is None or belief.history is None:
            return None
        return self.silence.log_factors(belief.history, belief.ee, operator_input, belief.positions)

    def _predict(self, log_joint: FloatArray, regimes: int = 1) -> FloatArray:
        """The prediction of :meth:`_predict_at` with the model's rate, and with two switch
        regimes the fast block's with the fast rate."""
        if regimes == 1:
            return self._predict_at(log_joint, self.switch_probability)
        modes = log_joint.shape[0] // regimes
        return np.concatenate(
            [
                self._predict_at(log_joint[:modes], self.switch_probability),
                self._predict_at(log_joint[modes:], self.fast_switch_probability),
            ]
        )

    @staticmethod
    def _predict_at(log_joint: FloatArray, eps: float) -> FloatArray:
        """``b'(j) = c·b(j) + ε/(N−1)·m`` per mode (``c = 1 − εN/(N−1)``, ``m`` the mode's
        mass), in log space.

        Up to ``_LOGADDEXP_MAX_GOALS`` goals with ``np.logaddexp`` (as before). Beyond, where
        NumPy's scalar ``logaddexp`` loop dominates the update, in linear space relative to
        each mode's largest entry ``p`` — ``p + log(c·e^(b−p) + ε/(N−1)·e^(log m − p))`` —
        with vectorised ``exp``/``log``: equal to the ``logaddexp`` form to rounding (≤ 1e-12
        in log-probability) and ~10× faster at 10 000 goals. Nothing under- or overflows: the
        scaled terms are at most 1 and the floor term is at least ``ε/(N−1)`` of the mode's
        mass.
        """
        n = log_joint.shape[1]
        if n == 1 or eps == 0.0:
            return log_joint
        keep = 1.0 - eps * n / (n - 1)  # share of b(j) itself; ≤ 0 once ε ≥ (n−1)/n
        if n <= _LOGADDEXP_MAX_GOALS and keep > 0.0:
            with np.errstate(divide="ignore"):
                mass = np.logaddexp.reduce(log_joint, axis=1, keepdims=True)
                moved = np.log(eps / (n - 1)) + mass
            return np.logaddexp(np.log1p(-eps * n / (n - 1)) + log_joint, moved)
        # a mode with no mass (row of −inf) gets a finite stand-in peak and stays at −inf
        peak = np.maximum(log_joint.max(axis=1, keepdims=True), _NO_MASS_PEAK)
        scaled = np.exp(log_joint - peak)
        with np.errstate(divide="ignore"):
            log_mass = peak + np.log(scaled.sum(axis=1, keepdims=True))
            floor = np.exp((math.log(eps / (n - 1)) + log_mass) - peak)
            mixed = keep * scaled + floor
            if keep < 0.0:
                mixed = np.maximum(mixed, 0.0)
            return peak + np.log(mixed)

    def update_with_evidence(
        self,
        belief: GoalBelief,
        ee_after: FloatArray,
        consistent_log_likelihood: FloatArray,
        random_log_likelihood: float,
        silence_log_factors: FloatArray | None = None,
    ) -> GoalBelief:
        """Belief after a step to ``ee_after`` (m) whose evidence was scored outside this
        updater: ``consistent_log_likelihood`` (N,) under each goal for the consistent
        operator, ``random_log_likelihood`` for the inconsistent one (e.g. a continuous
        direction, :class:`~sapomdp.autonomy.direction_likelihood.DirectionLikelihood`).
        Correct, normalise and predict as :meth:`update` does. ``silence_log_factors`` (N,) or
        (modes, N): the silence model's factor of the step's input, added to every mode or per
        mode (:meth:`ReactiveSilence.log_factors`); the history moves on under reactive silence
        whether or not a factor is given. No press is held afterwards: :meth:`update`,
        :meth:`with_hold` and :meth:`BeliefFilter.update_direction` track the held press."""
        loglik = np.asarray(consistent_log_likelihood, dtype=np.float64)
        evidence = np.tile(loglik, (belief.log_joint.shape[0], 1))
        evidence[INCONSISTENT :: belief.modes] = random_log_likelihood
        joint = belief.log_joint + evidence
        if silence_log_factors is not None:
            factors = np.asarray(silence_log_factors)
            if factors.ndim == 2 and belief.switch_regimes > 1:
                factors = np.tile(factors, (belief.switch_regimes, 1))
            joint = joint + factors
        joint = log_normalize(joint.ravel()).reshape(joint.shape)
        history = belief.history
        if self.silence is not None and history is not None:
            history = self.silence.shifted(history, belief.ee)
        return GoalBelief(
            np.asarray(ee_after, dtype=np.float64),
            self._predict(joint, belief.switch_regimes),
            belief.names,
            belief.positions,
            history,
            switch_regimes=belief.switch_regimes,
        )
