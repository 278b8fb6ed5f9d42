"""Means, standard errors and intervals are the textbook ones."""

from __future__ import annotations

import statistics

import pytest

from sapomdp.experiments.stats import mean_standard_error


def test_mean_standard_error_is_s_over_root_n() -> None:
    xs = [3.0, 5.0, 4.0, 8.0]
    mean, se = mean_standard_error(xs)
    assert mean == pytest.approx(5.0)
    assert se == pytest.approx(statistics.stdev(xs) / 2.0)
    assert mean_standard_error([2.5]) == (2.5, 0.0)
    with pytest.raises(ValueError, match="no values"):
        mean_standard_error([])
