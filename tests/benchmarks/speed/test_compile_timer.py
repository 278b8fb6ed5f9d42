from __future__ import annotations

import pytest

from sapomdp.benchmarks.speed.compile_timer import compile_times


def test_kernels_load_from_the_cache() -> None:
    t = compile_times(cold=False)
    assert t["first_call_s"] is None
    assert t["cached_s"] is not None and t["cached_s"] > 0


@pytest.mark.slow  # compiles every kernel into a fresh numba cache
def test_a_fresh_cache_is_compiled_then_loaded() -> None:
    t = compile_times(cold=True)
    assert t["first_call_s"] is not None and t["cached_s"] is not None
    assert t["first_call_s"] > t["cached_s"] > 0
