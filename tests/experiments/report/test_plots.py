from __future__ import annotations

import statistics

import numpy as np
import pytest

from sapomdp.experiments.report.plots import _band

T_975_DF1 = 12.706204736  #: t_{0.975, 1} from standard tables


def test_band_pads_with_last_values_and_is_student_t() -> None:
    mean, low, high = _band([[1.0, 2.0, 4.0], [3.0, 2.0]])  # the second holds 2.0 at step 3
    np.testing.assert_allclose(mean, [2.0, 2.0, 3.0])
    half = [T_975_DF1 * statistics.stdev(pair) / np.sqrt(2) for pair in ((1, 3), (2, 2), (4, 2))]
    np.testing.assert_allclose(low, np.subtract(mean, half))
    np.testing.assert_allclose(high, np.add(mean, half))


def test_one_curve_is_its_own_band() -> None:
    mean, low, high = _band([[0.5, 0.25]])
    for arr in (mean, low, high):
        assert arr.tolist() == pytest.approx([0.5, 0.25])
