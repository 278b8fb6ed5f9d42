from __future__ import annotations

import math

from sapomdp.benchmarks.speed.toolkit_rates import rocksample_rates, tag_rates
from tests.benchmarks.speed.conftest import TINY


def test_rocksample_rates_for_sapomdp_and_both_pomdp_py_builds() -> None:
    rates = rocksample_rates(TINY)
    assert set(rates) == {"numba", "pomdp_py", "pomdp_py_cython", "sims_per_decision_100ms"}
    assert all(math.isfinite(r) and r > 0 for r in rates.values())


def test_tag_rates_for_sapomdp_and_pomdp_py() -> None:
    rates = tag_rates(TINY)
    assert set(rates) == {"numba", "pomdp_py", "sims_per_decision_100ms"}
    assert all(math.isfinite(r) and r > 0 for r in rates.values())
