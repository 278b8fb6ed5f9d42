from __future__ import annotations

from pathlib import Path

from sapomdp.benchmarks.speed.sparse_bench import sparse_solve_timing

TAG = Path(__file__).parents[3] / "examples" / "problems" / "tag.pomdp"


def test_tag_timing_reports_bounds() -> None:
    out = sparse_solve_timing(TAG, "pbvi", budget_s=1.0)
    # read_s is reported, not bounded: a wall-clock limit fails on a loaded machine (6.9 s
    # measured with other work on the 2 cores); speed belongs to BENCHMARKS.md
    assert out["sparse"] and out["states"] == 870 and out["read_s"] > 0
    assert out["lower"] <= out["upper"] and out["table_bytes"] > 0
