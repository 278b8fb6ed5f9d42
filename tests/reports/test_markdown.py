from __future__ import annotations

import math

from sapomdp.experiments.stats import Interval
from sapomdp.reports.markdown import fmt


def test_fmt_handles_missing_values() -> None:
    assert fmt(Interval(None, None, None, 0), 2) == "—"
    assert fmt(Interval(1.0, None, None, 1), 2) == "1.00"
    assert fmt(Interval(1.0, 0.5, 1.5, 3), 1) == "1.0 [0.5, 1.5]"
    assert math.isclose(float(fmt(Interval(2.0, None, None, 1), 3)), 2.0)
