"""Means, standard errors and intervals are the textbook ones."""

from __future__ import annotations

import statistics

import pytest

from sapomdp.experiments.stats import (
    Interval,
    mean_interval,
    mean_standard_error,
    t_quantile,
    wilson_interval,
)

# t_{0.975, df} from standard tables.
T_TABLE = {
    1: 12.706204736,
    2: 4.302652730,
    3: 3.182446305,
    4: 2.776445105,
    9: 2.262157163,
    29: 2.045229642,
    120: 1.979930405,
}


@pytest.mark.parametrize(("df", "expected"), sorted(T_TABLE.items()))
def test_t_quantile_matches_tables(df: int, expected: float) -> None:
    assert t_quantile(0.975, df) == pytest.approx(expected, abs=1e-8)
    assert t_quantile(0.025, df) == pytest.approx(-expected, abs=1e-8)


def test_wilson_interval_known_values() -> None:
    # 7/10: Wilson 95 % interval (0.3968, 0.8922); 0/5 and 5/5 stay inside [0, 1].
    iv = wilson_interval(7, 10)
    assert (iv.low, iv.high) == pytest.approx((0.396778147, 0.892208733), abs=1e-8)
    zero, full = wilson_interval(0, 5), wilson_interval(5, 5)
    assert zero.low == 0.0 and zero.high == pytest.approx(0.434482, abs=1e-6)
    assert full.high == 1.0 and full.low == pytest.approx(1 - 0.434482, abs=1e-6)
    assert wilson_interval(0, 0) == Interval(None, None, None, 0)


def test_mean_interval_is_student_t() -> None:
    xs = [3.0, 5.0, 4.0, 8.0]
    iv = mean_interval(xs)
    half = T_TABLE[3] * statistics.stdev(xs) / 2.0
    assert (iv.estimate, iv.low, iv.high) == pytest.approx((5.0, 5.0 - half, 5.0 + half))
    assert mean_interval([2.0]) == Interval(2.0, None, None, 1)


def test_mean_standard_error_is_s_over_root_n() -> None:
    xs = [3.0, 5.0, 4.0, 8.0]
    mean, se = mean_standard_error(xs)
    assert mean == pytest.approx(5.0)
    assert se == pytest.approx(statistics.stdev(xs) / 2.0)
    assert mean_standard_error([2.5]) == (2.5, 0.0)
    with pytest.raises(ValueError, match="no values"):
        mean_standard_error([])
