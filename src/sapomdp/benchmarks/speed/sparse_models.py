"""Sparse tabular models in the bench: Tag and RockSample(7, 8) written as ``.pomdp`` files by
the project's writer, read back (the sparse reader is chosen by size) and solved with HSVI for
a fixed budget (:func:`~sapomdp.benchmarks.speed.sparse_bench.sparse_solve_timing`)."""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

from sapomdp.benchmarks.speed.settings import BenchSettings
from sapomdp.benchmarks.speed.sparse_bench import sparse_solve_timing
from sapomdp.problems.cassandra import write_pomdp
from sapomdp.problems.rocksample import rocksample
from sapomdp.problems.tag import tag


def sparse_timings(s: BenchSettings) -> dict[str, dict[str, Any]]:
    """``{"tag": ..., "rocksample_7_8": ...}``: read seconds, table bytes, HSVI's bounds at
    the initial belief after ``s.tag_solve_s`` / ``s.rocksample_solve_s`` seconds."""
    out: dict[str, dict[str, Any]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, model, budget_s in (
            ("tag", tag(), s.tag_solve_s),
            ("rocksample_7_8", rocksample(7, 8).to_sparse(), s.rocksample_solve_s),
        ):
            path = Path(tmp) / f"{name}.pomdp"
            write_pomdp(model, path)
            timing = sparse_solve_timing(path, "hsvi", budget_s)
            timing["model"] = name
            timing["budget_s"] = budget_s
            out[name] = timing
    return out
