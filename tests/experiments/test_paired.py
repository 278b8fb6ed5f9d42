"""Paired statistics against hand-computed values and scipy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy import stats as scipy_stats

from sapomdp.experiments.paired import (
    compare_binary,
    compare_numeric,
    exact_mcnemar,
    holm,
    rank_biserial,
    ratio_of_means,
)


def test_exact_mcnemar_is_the_binomial_tail_of_the_discordant_pairs() -> None:
    assert exact_mcnemar(6, 0) == pytest.approx(2 * 0.5**6)  # 0.03125
    assert exact_mcnemar(0, 6) == pytest.approx(0.03125)
    assert exact_mcnemar(5, 1) == pytest.approx(2 * (1 + 6) / 64)  # 0.21875
    assert exact_mcnemar(5, 0) == pytest.approx(0.0625)  # 5 one way is not enough
    assert exact_mcnemar(0, 0) == 1.0
    assert exact_mcnemar(3, 3) == 1.0


def test_binary_comparison_counts_the_discordant_pairs_and_bounds_the_difference() -> None:
    a = [True] * 8 + [False] * 2
    b = [True] * 2 + [False] * 8
    c = compare_binary(a, b)
    assert (c.n, c.a_count, c.b_count, c.a_only, c.b_only) == (10, 8, 2, 6, 0)
    assert c.difference.estimate == pytest.approx(0.6)
    # 6 of 6 discordant pairs favour a: Clopper-Pearson lower end of θ is 0.025^(1/6); the
    # upper is 1, so Δ = d/n (2θ − 1) runs from 0.6 (2·0.025^(1/6) − 1) to 0.6
    assert c.difference.low == pytest.approx(0.6 * (2 * 0.025 ** (1 / 6) - 1))
    assert c.difference.high == pytest.approx(0.6)
    assert c.p_value == pytest.approx(0.03125)
    assert c.odds_ratio == math.inf


def test_identical_outcomes_give_no_difference_and_p_1() -> None:
    c = compare_binary([True, False, True], [True, False, True])
    assert c.difference.estimate == 0.0 and c.p_value == 1.0 and c.odds_ratio is None


def test_wilcoxon_exact_against_a_hand_count() -> None:
    # differences 1..5 and −6: W+ = 15, W− = 6; P(W ≤ 6) over the 2^6 sign patterns is 14/64
    a = [1.0, 2.0, 3.0, 4.0, 5.0, 0.0, 7.0]
    b = [0.0, 0.0, 0.0, 0.0, 0.0, 6.0, 7.0]  # the last pair is a zero difference, dropped
    c = compare_numeric(a, b)
    assert c.method == "exact" and c.nonzero == 6 and c.n == 7
    assert c.p_value == pytest.approx(28 / 64)
    assert c.rank_biserial == pytest.approx((15 - 6) / 21)
    diffs = [1, 2, 3, 4, 5, -6, 0]
    assert c.mean_difference.estimate == pytest.approx(np.mean(diffs))
    half = scipy_stats.t.ppf(0.975, 6) * np.std(diffs, ddof=1) / math.sqrt(7)
    assert c.mean_difference.low == pytest.approx(np.mean(diffs) - half)
    assert c.median_difference == pytest.approx(np.median(diffs))


def test_wilcoxon_with_ties_uses_scipys_normal_approximation() -> None:
    rng = np.random.default_rng(3)
    a = rng.integers(0, 20, size=60).astype(float)
    b = a + rng.choice([-2.0, -1.0, 0.0, 1.0, 3.0], size=60)
    c = compare_numeric(list(a), list(b))
    expected = scipy_stats.wilcoxon(a - b, zero_method="wilcox", method="approx").pvalue
    assert c.method == "approx"
    assert c.p_value == pytest.approx(expected)


def test_no_difference_at_all_is_p_1() -> None:
    c = compare_numeric([3.0, 4.0], [3.0, 4.0])
    assert c.p_value == 1.0 and c.method == "none" and c.rank_biserial is None


def test_holm_against_hand_values() -> None:
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])
    assert holm([]) == []


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow], max_examples=80)
@given(st.lists(st.tuples(st.booleans(), st.booleans()), min_size=1, max_size=80))
def test_binary_interval_contains_the_estimate_and_stays_in_range(
    pairs: list[tuple[bool, bool]],
) -> None:
    c = compare_binary([x for x, _ in pairs], [y for _, y in pairs])
    d = c.difference
    assert d.low is not None and d.high is not None and d.estimate is not None
    assert -1.0 - 1e-12 <= d.low <= d.estimate + 1e-12 <= d.high + 2e-12 <= 1.0 + 3e-12
    assert 0.0 < c.p_value <= 1.0


@settings(deadline=None, suppress_health_check=[HealthCheck.too_slow], max_examples=80)
@given(st.lists(st.integers(-20, 20), min_size=1, max_size=60))
def test_rank_biserial_is_in_range_and_antisymmetric(diffs: list[int]) -> None:
    r = rank_biserial([float(d) for d in diffs])
    if all(d == 0 for d in diffs):
        assert r is None
        return
    assert r is not None and -1.0 <= r <= 1.0
    assert rank_biserial([-float(d) for d in diffs]) == pytest.approx(-r)


def test_ratio_of_means_is_exact_when_every_pair_has_the_same_ratio() -> None:
    b = [4.0, 7.0, 9.0, 12.0, 30.0]
    iv = ratio_of_means([1.1 * x for x in b], b)
    assert iv.estimate == pytest.approx(1.1)
    assert iv.low == pytest.approx(1.1) and iv.high == pytest.approx(1.1)


def test_ratio_of_means_agrees_with_scipys_paired_bootstrap() -> None:
    rng = np.random.default_rng(3)
    b = rng.poisson(9.0, 200).astype(float) + 1.0
    a = b * rng.lognormal(0.05, 0.2, 200)
    ours = ratio_of_means(a, b)
    theirs = scipy_stats.bootstrap(
        (a, b),
        lambda x, y, axis: x.mean(axis=axis) / y.mean(axis=axis),
        paired=True,
        vectorized=True,
        n_resamples=10_000,
        method="percentile",
        random_state=np.random.default_rng(11),
    ).confidence_interval
    assert ours.estimate == pytest.approx(a.mean() / b.mean())
    assert ours.low is not None and ours.high is not None
    assert ours.low < ours.estimate < ours.high
    # two independent 10 000-resample bootstraps: the same interval to Monte Carlo error
    assert ours.low == pytest.approx(theirs.low, abs=0.01)
    assert ours.high == pytest.approx(theirs.high, abs=0.01)
    assert ratio_of_means(a, b) == ours  # a fixed seed: the same report twice


def test_ratio_of_means_without_a_denominator_or_pairs_is_undefined() -> None:
    assert ratio_of_means([1.0, 2.0], [0.0, 0.0]).estimate is None
    assert ratio_of_means([], []).estimate is None
    one = ratio_of_means([3.0], [2.0])
    assert one.estimate == pytest.approx(1.5) and one.low is None
