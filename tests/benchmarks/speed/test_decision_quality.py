from __future__ import annotations

import math

from sapomdp.autonomy.config import SAConfig
from sapomdp.benchmarks.speed.decision_quality import decision_quality
from tests.benchmarks.speed.conftest import TINY


def test_every_planner_scored_with_paired_differences(paper: SAConfig) -> None:
    q = decision_quality(TINY, paper)
    assert set(q) == {"numba", "python", "pomdp_py", "numba_minus_python"}
    for planner in ("numba", "python", "pomdp_py"):
        row = q[planner]
        assert set(row) == {
            f"{key}{se}"
            for key in ("return", "success", "steps", "model_return")
            for se in ("", "_se")
        }
        assert all(math.isfinite(v) for v in row.values())
        assert all(row[k] >= 0 for k in row if k.endswith("_se"))
        assert 0.0 <= row["success"] <= 1.0
        assert 1.0 <= row["steps"] <= paper.episode.max_steps
    d = q["numba_minus_python"]
    assert set(d) == {"model_return", "model_return_se", "return", "return_se"}
    assert all(math.isfinite(v) for v in d.values())
    # Paired over the same seeds: the mean difference is the difference of the means.
    assert math.isclose(d["return"], q["numba"]["return"] - q["python"]["return"], abs_tol=1e-12)
    assert math.isclose(
        d["model_return"],
        q["numba"]["model_return"] - q["python"]["model_return"],
        abs_tol=1e-12,
    )
