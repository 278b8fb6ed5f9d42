"""Exact categorical beliefs stored as log-probabilities.

Every update adds log-likelihoods and renormalises with log-sum-exp, so no entry underflows to
zero and no NaN appears however many updates run: a goal that the evidence has driven towards
zero keeps a finite log-probability and can recover.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


class BeliefError(ValueError):
    """A belief was given invalid numbers (NaN, negative, wrong shape, all zero)."""


def log_normalize(log_weights: ArrayLike) -> FloatArray:
    """Return ``log_weights - logsumexp(log_weights)``; entries of ``-inf`` stay ``-inf``."""
    logw = np.asarray(log_weights, dtype=np.float64)
    if logw.ndim != 1 or logw.size == 0:
        raise BeliefError(f"expected a non-empty 1-D vector, got shape {logw.shape}")
    if np.isnan(logw).any() or np.isposinf(logw).any():
        raise BeliefError("log-weights contain NaN or +inf")
    peak = logw.max()
    if np.isneginf(peak):
        raise BeliefError("every weight is zero; the belief has no support")
    shifted = logw - peak
    return shifted - np.log(np.exp(shifted).sum())


@dataclass(frozen=True)
class CategoricalBelief:
    """A normalised distribution over ``n`` discrete hypotheses, held in log space.

    Immutable: :meth:`updated` and :meth:`predicted` return new beliefs, so a planner handed a
    belief cannot change the loop's copy.
    """

    log_probs: FloatArray

    def __post_init__(self) -> None:
        normalized = log_normalize(self.log_probs)
        normalized.setflags(write=False)
        object.__setattr__(self, "log_probs", normalized)

    @classmethod
    def uniform(cls, n: int) -> CategoricalBelief:
        if n < 1:
            raise BeliefError(f"a belief needs at least one hypothesis, got n={n}")
        return cls(np.zeros(n))

    @classmethod
    def from_probs(cls, probs: ArrayLike) -> CategoricalBelief:
        p = np.asarray(probs, dtype=np.float64)
        if p.ndim != 1 or p.size == 0:
            raise BeliefError(f"expected a non-empty 1-D probability vector, got shape {p.shape}")
        if not np.isfinite(p).all() or (p < 0).any():
            raise BeliefError(f"probabilities must be finite and non-negative, got {p.tolist()}")
        with np.errstate(divide="ignore"):
            return cls(np.log(p))

    @property
    def n(self) -> int:
        return int(self.log_probs.size)

    @property
    def probs(self) -> FloatArray:
        return np.exp(self.log_probs)

    def updated(self, log_likelihood: ArrayLike) -> CategoricalBelief:
        """Bayes' rule: ``b'(i) ∝ b(i)·L(i)`` with ``log L`` given (finite or ``-inf``)."""
        loglik = np.asarray(log_likelihood, dtype=np.float64)
        if loglik.shape != self.log_probs.shape:
            raise BeliefError(
                f"likelihood has shape {loglik.shape}, belief has {self.log_probs.shape}"
            )
        if np.isnan(loglik).any() or np.isposinf(loglik).any():
            raise BeliefError("log-likelihood contains NaN or +inf")
        combined = self.log_probs + loglik
        if np.isneginf(combined).all():
            raise BeliefError("the observation has zero likelihood under every hypothesis")
        return CategoricalBelief(combined)

    def predicted(self, switch_probability: float) -> CategoricalBelief:
        """Prediction step for a hypothesis that switches uniformly to another with prob ``ε``.

        ``b'(j) = (1 - ε) b(j) + ε/(n-1) (1 - b(j))``, computed in O(n) in log space.
        """
        eps = float(switch_probability)
        if not 0.0 <= eps <= 1.0 or not np.isfinite(eps):
            raise BeliefError(f"switch probability must be in [0, 1], got {switch_probability}")
        n = self.n
        if n == 1 or eps == 0.0:
            return self
        stay = 1.0 - eps * n / (n - 1)  # coefficient of b(j) after collecting terms
        floor = np.log(eps) - np.log(n - 1)  # eps / (n-1) itself can underflow to 0
        if stay > 0.0:
            mixed = np.logaddexp(np.log(stay) + self.log_probs, floor)
        else:  # ε ≥ (n-1)/n: the mix is no longer a convex blend with b; compute it directly
            mixed = np.log(np.maximum(stay * self.probs + eps / (n - 1), 1e-300))
        return CategoricalBelief(mixed)

    def sample(self, rng: np.random.Generator) -> int:
        return int(rng.choice(self.n, p=self.probs))

    def argmax(self) -> int:
        return int(np.argmax(self.log_probs))

    def as_dict(self, names: Sequence[str]) -> dict[str, float]:
        if len(names) != self.n:
            raise BeliefError(f"{len(names)} names for a belief over {self.n} hypotheses")
        return {name: float(p) for name, p in zip(names, self.probs, strict=True)}
