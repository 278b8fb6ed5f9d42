"""The numba kernels' start-up cost: compiling into a fresh cache, and loading from the cache."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

_WARM_UP = """
import time
start = time.perf_counter()
import numpy as np
from sapomdp.solvers import pomcp_numba
from sapomdp.autonomy.likelihood import key_log_probs
from sapomdp.autonomy.config import SAConfig
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.problems.tiger import Tiger
pomcp_numba.warm_up(Tiger().compiled_model())
pomcp_numba.warm_up(SharedAutonomyPOMDP.from_config(SAConfig()).compiled_model())
key_log_probs(np.zeros(3), np.ones((2, 3)), np.eye(3), 0.01, 0.01)
print(time.perf_counter() - start)
"""


def _time_warm_up(env: dict[str, str]) -> float:
    done = subprocess.run(
        [sys.executable, "-c", _WARM_UP], env=env, check=True, capture_output=True, text=True
    )
    return float(done.stdout.strip().splitlines()[-1])


def compile_times(cold: bool) -> dict[str, float | None]:
    """Seconds to import and run every kernel once in a new process: into an empty numba cache
    (``first_call_s``, only when ``cold``: the first run on a machine; else ``None``) and from
    the cache (``cached_s``; when ``cold``, the one just filled, else numba's usual cache,
    which this process has already filled)."""
    if not cold:
        return {"first_call_s": None, "cached_s": _time_warm_up(dict(os.environ))}
    with tempfile.TemporaryDirectory(prefix="sapomdp-numba-") as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        first = _time_warm_up(env)
        return {"first_call_s": first, "cached_s": _time_warm_up(env)}
