"""Continuous operator input in the progress (legibility) likelihood.

A stick, a SpaceMouse or a ROS Twist gives a *direction* ``u`` (unit vector, workspace frame)
and a speed, not one of K keys. With ``s = f·step`` the displacement the operator asks for in
one Δt (``f`` ∈ (0, 1] the speed as a share of the full speed ``step/Δt``), the progress model
of :mod:`sapomdp.autonomy.likelihood` generalises to

    log p(u | g) = U_g(u) − log Z_g,   U_g(u) = −(s + ‖g − (x + s·u)‖ − ‖g − x‖) / β,

with ``Z_g`` the integral (or sum) of ``exp U_g`` over the *choice set* of directions the
operator chooses from:

- **keys** (the K key directions, :func:`set_log_probs`): exactly
  :func:`~sapomdp.autonomy.likelihood.key_log_probs` (the same floating-point operations; a
  test checks bit-for-bit equality) — a key press is a choice among K keys;
- **3D stick**: the uniform probability measure on the sphere, *exactly*
  (:func:`sphere_log_normaliser`, closed form: with ``c = cos∠(u, g − x)`` the integrand
  depends on ``c`` only and ``∫ e^{−r/β} dc = (sd)⁻¹ ∫ r e^{−r/β} dr``);
- **2D stick** (the end effector moves in x/y): the uniform probability measure on the circle,
  on a fine fixed set of 248 angles to the goal's direction (:func:`circle_log_normaliser`,
  graded Gauss–Legendre): relative error of ``Z`` below 1e-10 for ``0.01 ≤ s/β ≤ 100`` and
  any distance to the goal, measured against ``scipy.integrate.quad`` in
  ``tests/autonomy/test_direction_likelihood.py`` (equally spaced directions would converge
  slowly where the goal is one step away: the integrand has a kink there).

Densities are with respect to the set's measure (total mass 1 for the sphere and circle, K for
the keys), so an operator pressing at random has log-density ``−log(total mass)``
(:data:`RANDOM_DIRECTION_LOG_DENSITY`): 0 for a stick, ``−log K`` for keys, as in
:class:`~sapomdp.autonomy.belief.GoalBeliefUpdater`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from sapomdp.autonomy.geometry import FloatArray
from sapomdp.config import Space

#: The 2D circle's quadrature: ``CIRCLE_ORDER``-point Gauss–Legendre on ``CIRCLE_LEVELS + 1``
#: intervals of the angle, halving toward the goal's direction (248 angles).
CIRCLE_LEVELS = 30
CIRCLE_ORDER = 8

#: Below this distance to a goal (m) the sphere's normaliser takes its limit ``d → 0``.
_NEAR_GOAL_M = 1e-12

#: ``1 − (1 + x)e^{−x}`` is summed as its series below this ``x`` (no cancellation).
_SERIES_BELOW = 0.1

#: Log-density of a direction chosen at random under a stick's measure (total mass 1): what
#: the inconsistent operator's input scores (``−log K`` for a key press).
RANDOM_DIRECTION_LOG_DENSITY = 0.0


def direction_utilities(
    ee: FloatArray, goals: FloatArray, dirs: FloatArray, step: float, temperature: float
) -> FloatArray:
    """``U_g(d) = −(s + ‖g − (x + s·d)‖ − ‖g − x‖) / β`` for every goal and direction,
    shape (N, M); ``ee`` (3,) and ``goals`` (N, 3) in m, ``dirs`` (M, 3), ``step`` s and
    ``temperature`` β in m. The operations and their order are those of the compiled key
    kernel (:func:`sapomdp.autonomy.kernels.key_utilities`)."""
    ee = np.asarray(ee, dtype=np.float64)
    goals = np.asarray(goals, dtype=np.float64)
    dirs = np.asarray(dirs, dtype=np.float64).reshape(-1, 3)
    g = goals - ee
    before = np.sqrt((g[:, 0] * g[:, 0] + g[:, 1] * g[:, 1]) + g[:, 2] * g[:, 2])
    after = ee + step * dirs  # (M, 3)
    e = goals[:, None, :] - after[None, :, :]
    cost_to_go = np.sqrt((e[..., 0] * e[..., 0] + e[..., 1] * e[..., 1]) + e[..., 2] * e[..., 2])
    return np.asarray(-(step + cost_to_go - before[:, None]) / temperature)


def set_log_probs(
    ee: FloatArray,
    goals: FloatArray,
    u: FloatArray,
    step: float,
    temperature: float,
    choice_set: FloatArray,
) -> FloatArray:
    """``log p(u | g)`` (N,) normalised over the directions ``choice_set`` (M, 3), each of
    weight 1: ``U_g(u) − log Σ_d exp U_g(d)``. With the keys as the set this is
    :func:`~sapomdp.autonomy.likelihood.key_log_prob` of the key ``u``, to the last bit."""
    from sapomdp.autonomy.kernels import column_sums

    utility = direction_utilities(ee, goals, u, step, temperature)[:, 0]
    table = direction_utilities(ee, goals, choice_set, step, temperature).T  # (M, N)
    peak = table[0].copy()
    for k in range(1, len(table)):
        peak = np.maximum(peak, table[k])
    log_z = peak + np.log(column_sums(np.exp(table - peak)))
    return np.asarray(utility - log_z)


def _one_minus_exp_poly(x: FloatArray) -> FloatArray:
    """``1 − (1 + x)·e^{−x}`` for ``x ≥ 0`` without cancellation near 0: below
    :data:`_SERIES_BELOW` its series ``Σ_{n≥2} (−1)^n (n − 1) xⁿ/n!`` to n = 13 (the rest is
    below 1e-16 of the sum)."""
    direct = -np.expm1(-x) - x * np.exp(-x)
    term = x * x / 2.0
    series = term.copy()
    for n in range(3, 14):
        term = term * x / n
        series = series + (-1) ** n * (n - 1) * term
    return np.asarray(np.where(x < _SERIES_BELOW, series, direct))


def sphere_log_normaliser(
    ee: FloatArray, goals: FloatArray, step: float, temperature: float
) -> FloatArray:
    """``log ∫ exp U_g(u) dσ(u)`` (N,) over the unit sphere with σ the uniform probability
    measure, exactly. With ``d = ‖g − x‖``, ``r₁ = |d − s|``, ``Δ = 2·min(d, s)``:
    ``Z = e^{−(s−d+r₁)/β} · I / (2sd)``, ``I = β(r₁(1 − e^{−Δ/β}) + β(1 − (1 + Δ/β)e^{−Δ/β}))``;
    at ``d → 0`` the integrand is constant and ``Z = e^{−2s/β}``."""
    g = np.asarray(goals, dtype=np.float64) - np.asarray(ee, dtype=np.float64)
    d = np.sqrt(np.sum(g * g, axis=1))
    s, beta = float(step), float(temperature)
    r1 = np.abs(d - s)
    x = 2.0 * np.minimum(d, s) / beta
    integral = beta * (r1 * -np.expm1(-x) + beta * _one_minus_exp_poly(x))
    near = d <= _NEAR_GOAL_M
    safe_d = np.where(near, 1.0, d)
    with np.errstate(divide="ignore"):
        ratio = np.where(near, 0.0, np.log(np.where(near, 1.0, integral)) - np.log(2 * s * safe_d))
    return np.asarray(-(s - d + r1) / beta + ratio)


def _graded_gauss_legendre(levels: int, order: int) -> tuple[FloatArray, FloatArray]:
    """Nodes (rad) and weights of ``order``-point Gauss–Legendre on each interval
    ``[π·2^{−k−1}, π·2^{−k}]``, ``k < levels``, and on ``[0, π·2^{−levels}]``."""
    x, w = np.polynomial.legendre.leggauss(order)
    bounds = [math.pi * 2.0**-k for k in range(levels + 1)] + [0.0]
    nodes = [lo + (hi - lo) * (x + 1) / 2 for hi, lo in itertools.pairwise(bounds)]
    weights = [w * (hi - lo) / 2 for hi, lo in itertools.pairwise(bounds)]
    return np.concatenate(nodes), np.concatenate(weights)


#: The circle's fixed quadrature in the angle θ ∈ [0, π] between ``u`` and ``g − x``.
CIRCLE_ANGLES, _CIRCLE_WEIGHTS = _graded_gauss_legendre(CIRCLE_LEVELS, CIRCLE_ORDER)
_CIRCLE_LOG_WEIGHTS = np.log(_CIRCLE_WEIGHTS / math.pi)


def circle_log_normaliser(
    ee: FloatArray, goals: FloatArray, step: float, temperature: float
) -> FloatArray:
    """``log ∫ exp U_g(u) dσ(u)`` (N,) over the unit circle in the x/y plane with σ the uniform
    probability measure: ``U_g`` depends on the angle θ between ``u`` and ``g − x`` only, so
    ``Z_g = π⁻¹ ∫₀^π exp U_g(θ) dθ``, summed on :data:`CIRCLE_ANGLES` in log space. The nodes
    are graded toward θ = 0, where the integrand has a kink when the goal is one step away."""
    g = np.asarray(goals, dtype=np.float64) - np.asarray(ee, dtype=np.float64)
    d = np.sqrt(np.sum(g * g, axis=1))[:, None]
    s, beta = float(step), float(temperature)
    r = np.sqrt(np.maximum(d * d + s * s - 2.0 * s * d * np.cos(CIRCLE_ANGLES), 0.0))
    terms = -(s + r - d) / beta + _CIRCLE_LOG_WEIGHTS
    peak = terms.max(axis=1)
    return np.asarray(peak + np.log(np.exp(terms - peak[:, None]).sum(axis=1)))


@dataclass(frozen=True)
class DirectionLikelihood:
    """``log p(u | g)`` of a continuous direction: exact sphere normaliser in 3D, the
    :func:`circle_log_normaliser` in 2D. ``temperature`` β and ``step`` (full-speed
    displacement per Δt) in m."""

    temperature: float
    step: float
    space: Space

    def log_likelihood(
        self, ee_before: FloatArray, direction: FloatArray, fraction: float, goals: FloatArray
    ) -> FloatArray:
        """Log-density (N,) of the unit ``direction`` (3,) at speed ``fraction`` ∈ (0, 1] of
        full speed, from ``ee_before`` (m), under each goal (N, 3). In 2D the direction's z
        must be 0 (the goals lie in the plane of the end effector)."""
        s = float(fraction) * self.step
        u = np.asarray(direction, dtype=np.float64).reshape(1, 3)
        if self.space is Space.TWO_D:
            log_z = circle_log_normaliser(ee_before, goals, s, self.temperature)
        else:
            log_z = sphere_log_normaliser(ee_before, goals, s, self.temperature)
        utility = direction_utilities(ee_before, goals, u, s, self.temperature)[:, 0]
        return np.asarray(utility - log_z)
