"""Sparse-model timings for ``sapomdp bench``: read a ``.pomdp`` file, then solve it with HSVI
or PBVI for a fixed budget, and report the seconds taken, the table memory and the bounds."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from sapomdp.problems.cassandra import read_pomdp
from sapomdp.solvers.hsvi import HSVISolver
from sapomdp.solvers.pbvi import PBVISolver


def sparse_solve_timing(
    path: str | Path, solver: str = "hsvi", budget_s: float = 30.0
) -> dict[str, Any]:
    """``read_s`` (seconds to read ``path``), ``table_bytes``, and the solver's ``lower`` /
    ``upper`` bounds at the initial belief after ``budget_s`` seconds (``solve_s`` measured)."""
    tick = time.perf_counter()
    model = read_pomdp(path)
    read_s = time.perf_counter() - tick
    planner = (
        HSVISolver(max_time_s=budget_s) if solver == "hsvi" else PBVISolver(max_time_s=budget_s)
    )
    tick = time.perf_counter()
    stats = planner.solve(model).stats
    assert stats is not None
    return {
        "model": str(path),
        "sparse": type(model).__name__ == "SparseTabularPOMDP",
        "states": model.n_states,
        "read_s": read_s,
        "table_bytes": getattr(model, "nbytes", None),
        "solver": solver,
        "solve_s": time.perf_counter() - tick,
        "lower": stats.lower,
        "upper": stats.upper,
    }
