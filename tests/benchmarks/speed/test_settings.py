from __future__ import annotations

import pytest

from sapomdp.benchmarks.speed.settings import FULL, QUICK, BenchSettings


@pytest.mark.parametrize("s", [FULL, QUICK], ids=["full", "quick"])
def test_model_episodes_include_the_closed_loop_seeds(s: BenchSettings) -> None:
    assert s.model_episodes >= s.episodes >= 1
    assert s.decision_s > 0


def test_quick_is_smaller_than_full() -> None:
    sizes = ("tiger_sims", "tiger_sims_python", "sa_sims", "sa_sims_python", "episodes")
    for size in (*sizes, "toolkit_sims", "tag_solve_s", "rocksample_solve_s"):
        assert getattr(QUICK, size) < getattr(FULL, size)
    assert not QUICK.cold_compile and FULL.cold_compile
