"""PBVI's time to bring Tiger's lower bound near the optimum (the toolkit's point-based solver)."""

from __future__ import annotations

import time
from typing import Any

from sapomdp.problems.tiger import Tiger
from sapomdp.solvers.pbvi import PBVISolver

TIGER_OPTIMUM = 19.37  #: optimal value of Tiger at the uniform belief (γ = 0.95)


def pbvi_tiger() -> dict[str, Any]:
    """Seconds until PBVI's lower bound at the uniform belief is within 0.01 of 19.37
    (``time_to_0.01_s``, ``None`` when it never is; ``status`` says which), the backup sweeps
    it took, the final bounds and the whole solve's wall time (``solve_s``)."""
    model = Tiger().to_tabular()
    start = time.perf_counter()
    policy = PBVISolver(max_time_s=60.0, target_gap=1e-3).solve(model)
    wall = time.perf_counter() - start
    stats = policy.stats
    if stats is None:
        raise RuntimeError("PBVISolver returned a policy without solve statistics")
    within = [p for p in stats.trace if abs(p.lower - TIGER_OPTIMUM) <= 0.01]
    return {
        "status": "ok" if within else "not within 0.01",
        "time_to_0.01_s": within[0].time_s if within else None,
        "iterations_to_0.01": within[0].iterations if within else None,
        "final_lower": stats.lower,
        "final_upper": stats.upper,
        "solve_s": wall,
    }
