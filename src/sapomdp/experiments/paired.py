"""Paired comparisons of two methods on the same episodes (the same layouts and seeds), with
:mod:`scipy.stats`.

- Binary outcomes (success, wrong grasp): the exact McNemar test, i.e. the two-sided exact
  binomial test of the discordant pairs (``a`` only vs ``b`` only) against 1/2. Effect size: the
  difference of the two proportions ``Δ = (n_a_only − n_b_only) / n`` with a 95 % interval
  conditional on the number of discordant pairs ``d``: ``Δ = d/n · (2θ − 1)`` with θ's exact
  Clopper–Pearson interval; and the conditional odds ratio ``n_a_only / n_b_only``.
- Numbers (inputs, time to goal): the Wilcoxon signed-rank test of the differences ``a − b``
  (zero differences dropped, as ``zero_method = "wilcox"``; the exact distribution for at
  most 50 non-zero differences without ties, else the normal approximation with tie
  correction). Effect sizes: the mean difference with its Student-t 95 %
  interval, the median difference, and the matched-pairs rank-biserial correlation
  ``r = (W⁺ − W⁻) / (W⁺ + W⁻)`` (−1: ``a`` smaller in every pair, +1: larger); and the ratio
  of the means ``mean(a) / mean(b)`` with a paired-bootstrap percentile 95 % interval
  (:func:`ratio_of_means`: the pairs resampled together, a fixed seed, so a report is
  reproducible).
- :func:`holm` adjusts a family of p-values (Holm–Bonferroni).

Every test returns ``p = 1`` when there is nothing to test (no discordant pair, no non-zero
difference).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as scipy_stats

from sapomdp.experiments.stats import Interval, mean_interval


@dataclass(frozen=True)
class BinaryComparison:
    """Two methods' binary outcome on ``n`` paired episodes."""

    n: int
    a_count: int  #: episodes with the outcome under ``a``
    b_count: int
    a_only: int  #: discordant pairs: the outcome under ``a`` only
    b_only: int
    difference: Interval  #: ``(a_count − b_count) / n`` with its conditional exact interval
    odds_ratio: float | None  #: ``a_only / b_only`` (``None`` when both are 0; inf if b_only = 0)
    p_value: float  #: exact McNemar (two-sided)


@dataclass(frozen=True)
class NumericComparison:
    """Two methods' number per episode on ``n`` paired episodes (differences ``a − b``)."""

    n: int
    a_mean: float | None
    b_mean: float | None
    mean_difference: Interval  #: with its Student-t 95 % interval
    ratio_of_means: Interval  #: ``mean(a) / mean(b)``, paired bootstrap (None if mean(b) = 0)
    median_difference: float | None
    rank_biserial: float | None  #: matched-pairs rank-biserial correlation, −1..1
    nonzero: int  #: pairs with a non-zero difference (the test's sample)
    p_value: float  #: Wilcoxon signed-rank (two-sided)
    method: str  #: "exact", "approx" or "none" (nothing to test)


def exact_mcnemar(a_only: int, b_only: int) -> float:
    """Two-sided exact McNemar p-value of the discordant counts (1 when there are none)."""
    d = a_only + b_only
    if d == 0:
        return 1.0
    return float(scipy_stats.binomtest(a_only, d, 0.5, alternative="two-sided").pvalue)


def compare_binary(a: Sequence[bool], b: Sequence[bool], level: float = 0.95) -> BinaryComparison:
    """Paired comparison of a binary outcome; ``a[i]`` and ``b[i]`` are the same episode."""
    if len(a) != len(b):
        raise ValueError(f"paired samples differ in length ({len(a)} vs {len(b)})")
    n = len(a)
    a_only = sum(1 for x, y in zip(a, b, strict=True) if x and not y)
    b_only = sum(1 for x, y in zip(a, b, strict=True) if y and not x)
    d = a_only + b_only
    if n == 0:
        diff = Interval(None, None, None, 0)
    elif d == 0:
        diff = Interval(0.0, 0.0, 0.0, n)
    else:
        ci = scipy_stats.binomtest(a_only, d, 0.5).proportion_ci(level, method="exact")
        scale = d / n
        diff = Interval(
            (a_only - b_only) / n, scale * (2 * ci.low - 1), scale * (2 * ci.high - 1), n
        )
    if d == 0:
        odds: float | None = None
    elif b_only == 0:
        odds = float("inf")
    else:
        odds = a_only / b_only
    return BinaryComparison(
        n=n,
        a_count=sum(1 for x in a if x),
        b_count=sum(1 for y in b if y),
        a_only=a_only,
        b_only=b_only,
        difference=diff,
        odds_ratio=odds,
        p_value=exact_mcnemar(a_only, b_only),
    )


def rank_biserial(differences: Sequence[float]) -> float | None:
    """Matched-pairs rank-biserial correlation of the non-zero differences (``None``: none)."""
    d = np.asarray([x for x in differences if x != 0], dtype=np.float64)
    if len(d) == 0:
        return None
    ranks = scipy_stats.rankdata(np.abs(d))
    plus, minus = float(ranks[d > 0].sum()), float(ranks[d < 0].sum())
    return (plus - minus) / (plus + minus)


#: Paired-bootstrap resamples of :func:`ratio_of_means`, drawn in chunks of this many.
BOOTSTRAP_RESAMPLES = 10_000
_BOOTSTRAP_CHUNK = 1_000


def ratio_of_means(
    a: Sequence[float],
    b: Sequence[float],
    level: float = 0.95,
    resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = 0,
) -> Interval:
    """``mean(a) / mean(b)`` with its paired-bootstrap percentile interval: the pairs
    ``(a[i], b[i])`` resampled together ``resamples`` times from ``numpy.random.default_rng(seed)``
    (resamples whose ``b`` mean is 0 are dropped). Nothing for no pairs or ``mean(b) = 0``; no
    interval for one pair."""
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    n = len(x)
    if n == 0 or y.mean() == 0:
        return Interval(None, None, None, n)
    estimate = float(x.mean() / y.mean())
    if n < 2:
        return Interval(estimate, None, None, n)
    rng = np.random.default_rng(seed)
    ratios = []
    for start in range(0, resamples, _BOOTSTRAP_CHUNK):
        idx = rng.integers(0, n, size=(min(_BOOTSTRAP_CHUNK, resamples - start), n))
        num, den = x[idx].mean(axis=1), y[idx].mean(axis=1)
        ratios.append(num[den != 0] / den[den != 0])
    r = np.concatenate(ratios)
    tail = 100.0 * (1.0 - level) / 2.0
    low, high = np.percentile(r, [tail, 100.0 - tail])
    return Interval(estimate, float(low), float(high), n)


def compare_numeric(a: Sequence[float], b: Sequence[float]) -> NumericComparison:
    """Paired comparison of a number; ``a[i]`` and ``b[i]`` are the same episode."""
    if len(a) != len(b):
        raise ValueError(f"paired samples differ in length ({len(a)} vs {len(b)})")
    n = len(a)
    diffs = [float(x) - float(y) for x, y in zip(a, b, strict=True)]
    nonzero = sum(1 for x in diffs if x != 0)
    if nonzero == 0:
        p, method = 1.0, "none"
    else:
        magnitudes = {abs(x) for x in diffs if x != 0}
        method = "exact" if nonzero <= 50 and len(magnitudes) == nonzero else "approx"
        result = scipy_stats.wilcoxon(
            [x for x in diffs if x != 0], alternative="two-sided", method=method
        )
        p = float(result.pvalue)
    return NumericComparison(
        n=n,
        a_mean=float(np.mean(a)) if n else None,
        b_mean=float(np.mean(b)) if n else None,
        mean_difference=mean_interval(diffs),
        ratio_of_means=ratio_of_means(a, b),
        median_difference=float(np.median(diffs)) if n else None,
        rank_biserial=rank_biserial(diffs),
        nonzero=nonzero,
        p_value=p,
        method=method,
    )


def holm(p_values: Sequence[float]) -> list[float]:
    """Holm–Bonferroni adjusted p-values, in the input order (each capped at 1)."""
    m = len(p_values)
    order = sorted(range(m), key=lambda i: p_values[i])
    adjusted = [0.0] * m
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p_values[i]))
        adjusted[i] = running
    return adjusted
