from __future__ import annotations

import os

import numpy as np

from sapomdp.benchmarks.speed.machine import machine


def test_machine_reports_cores_load_and_versions() -> None:
    m = machine()
    assert set(m) == {"nproc", "cpu", "python", "numpy", "numba", "pomdp_py", "load_average_1min"}
    assert m["nproc"] == os.cpu_count() and m["nproc"] >= 1
    assert m["cpu"]
    assert m["numpy"] == np.__version__
    assert all(isinstance(m[k], str) and m[k] for k in ("python", "numba", "pomdp_py"))
    assert m["load_average_1min"] >= 0
