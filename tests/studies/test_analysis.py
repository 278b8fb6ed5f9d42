"""Paired statistics against scipy and by hand; per-condition numbers from a real study."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats

from sapomdp.errors import UserError
from sapomdp.studies.analysis import analyse, paired_test, rank_biserial
from sapomdp.studies.drivers import SimulatedDriver, StudyIO
from sapomdp.studies.runner import run_study
from tests.studies.conftest import write_protocol


def test_paired_test_matches_scipy_and_the_effect_size_definitions() -> None:
    cond = [40.0, 35.0, 50.0, 42.0, 38.0]
    base = [55.0, 50.0, 49.0, 60.0, 47.0]
    t = paired_test("inputs", "pomcp", "teleop", cond, base)
    d = np.subtract(cond, base)
    ref_t = stats.ttest_rel(cond, base)
    ref_w = stats.wilcoxon(cond, base)
    assert t.pairs == 5
    assert t.t_statistic == pytest.approx(ref_t.statistic)
    assert t.t_p == pytest.approx(ref_t.pvalue)
    assert t.cohens_dz == pytest.approx(d.mean() / d.std(ddof=1))
    assert t.wilcoxon_statistic == pytest.approx(ref_w.statistic)
    assert t.wilcoxon_p == pytest.approx(ref_w.pvalue)
    # |d| = 15 15 1 18 9 -> ranks 3.5 3.5 1 5 2; R+ = 1 (the +1), R- = 14
    assert t.rank_biserial == pytest.approx((1 - 14) / 15)
    assert t.mean_difference.estimate == pytest.approx(d.mean())
    low, high = t.mean_difference.low, t.mean_difference.high
    assert low is not None and high is not None and low < d.mean() < high


@given(st.lists(st.floats(-100, 100, allow_nan=False), min_size=1, max_size=30))
def test_rank_biserial_is_bounded_and_antisymmetric(diffs: list[float]) -> None:
    r = rank_biserial(diffs)
    if all(x == 0.0 for x in diffs):
        assert r is None
        return
    assert r is not None and -1.0 <= r <= 1.0
    flipped = rank_biserial([-x for x in diffs])
    assert flipped is not None and math.isclose(flipped, -r, abs_tol=1e-12)


def test_degenerate_pairs_say_why_there_is_no_test() -> None:
    assert paired_test("m", "a", "b", [], []).note == "not measured in both conditions"
    one = paired_test("m", "a", "b", [1.0], [2.0])
    assert one.t_p is None and "one participant" in one.note
    same = paired_test("m", "a", "b", [1.0, 2.0], [1.0, 2.0])
    assert same.note == "no differences" and same.wilcoxon_p is None
    shift = paired_test("m", "a", "b", [2.0, 3.0, 4.0], [1.0, 2.0, 3.0])
    assert shift.t_statistic is None and shift.cohens_dz is None
    assert shift.rank_biserial == 1.0 and shift.wilcoxon_p is not None


def test_analysis_of_a_simulated_study(tmp_path: Path) -> None:
    spec = write_protocol(tmp_path)
    study = tmp_path / "study"
    for pid in ("P01", "P02", "P03"):
        run_study(
            spec, pid, study, SimulatedDriver("switching"), StudyIO(io.StringIO(), io.StringIO())
        )
    a = analyse(study)
    assert len(a.trials) == 3 * 3 * 2  # measured only: practice left out
    assert [c.name for c in a.conditions] == ["teleop", "blend", "pomcp"]
    for c in a.conditions:
        assert c.participants == 3 and c.trials == 6
        assert c.raw_tlx.n == 0 and c.preference_rank.n == 0  # nobody answered
        own = [t for t in a.trials if t.condition == c.name]
        assert c.success.estimate == sum(t.success for t in own) / 6
        per_participant = [
            np.mean([t.operator_inputs for t in own if t.participant == p])
            for p in ("P01", "P02", "P03")
        ]
        assert c.operator_inputs.estimate == pytest.approx(np.mean(per_participant))
    tests = {(t.condition, t.metric): t for t in a.paired}
    assert set(tests) == {
        (c, m)
        for c in ("blend", "pomcp")
        for m in (
            "success rate",
            "time to grasp (s)",
            "operator inputs",
            "wrong-grasp rate",
            "raw TLX",
        )
    }
    assert tests[("pomcp", "operator inputs")].pairs == 3
    assert tests[("pomcp", "raw TLX")].pairs == 0


def test_an_empty_study_has_nothing_to_report(tmp_path: Path) -> None:
    with pytest.raises(UserError, match="not a study directory"):
        analyse(tmp_path)


def test_differences_equal_up_to_rounding_count_as_constant() -> None:
    base = [6.2, 7.3]
    cond = [b - 1.1 for b in base]  # 6.2 - 1.1 and 7.3 - 1.1 differ from -1.1 in the last bits
    shift = paired_test("time", "a", "b", cond, base)
    assert shift.t_statistic is None and "the same" in shift.note
