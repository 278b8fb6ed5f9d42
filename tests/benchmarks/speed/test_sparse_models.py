from __future__ import annotations

import pytest

from sapomdp.benchmarks.speed.sparse_models import sparse_timings
from tests.benchmarks.speed.conftest import TINY


@pytest.mark.slow  # writes and reads the 8.7 MB RockSample(7, 8) file (~15 s)
def test_sparse_timings_read_and_bound_tag_and_rocksample() -> None:
    out = sparse_timings(TINY)
    assert set(out) == {"tag", "rocksample_7_8"}
    assert out["tag"]["states"] == 870 and out["rocksample_7_8"]["states"] == 12_545
    for t in out.values():
        assert t["sparse"] and t["read_s"] > 0 and t["table_bytes"] > 0
        assert t["lower"] <= t["upper"] and t["budget_s"] == TINY.tag_solve_s
