"""The machine a bench ran on: CPUs, load and the versions that matter for the timings."""

from __future__ import annotations

import os
import platform
from importlib.metadata import version
from pathlib import Path
from typing import Any

import numpy as np


def machine() -> dict[str, Any]:
    """``nproc`` (logical CPUs), ``cpu`` (model name, ``unknown`` without /proc/cpuinfo), the
    Python, numpy, numba and pomdp-py versions, and the 1-minute load average (NaN where the
    platform has none)."""
    import numba

    model = "unknown"
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    return {
        "nproc": os.cpu_count(),
        "cpu": model,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "pomdp_py": version("pomdp-py"),
        "load_average_1min": load,
    }
