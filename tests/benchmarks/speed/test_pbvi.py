from __future__ import annotations

from sapomdp.benchmarks.speed.pbvi import TIGER_OPTIMUM, pbvi_tiger


def test_pbvi_reaches_tiger_optimum() -> None:
    r = pbvi_tiger()
    assert r["status"] == "ok"
    assert 0 < r["time_to_0.01_s"] <= r["solve_s"]
    assert r["iterations_to_0.01"] >= 1
    assert abs(r["final_lower"] - TIGER_OPTIMUM) <= 0.01
    assert r["final_lower"] <= r["final_upper"] + 1e-9
