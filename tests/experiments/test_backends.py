"""The process pool, in-process and Ray backends give the same results for the same seeds.

Planning time and wall time (``planning_ms_*``, ``wall_time_s``) are excluded: they are the
only machine-dependent columns; POMCP runs on a simulation-count budget.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from sapomdp.experiments.backends import BackendKind
from sapomdp.experiments.sweep import run_sweep
from tests.experiments.conftest import comparable, read_csv, write_spec

SPEC = """
scenario = "paper"
repetitions = 2
[set]
"planner.budget_simulations" = 5
"planner.budget_seconds" = 0.0
"episode.max_steps" = 30
[grid]
"planner.kind" = ["pomcp", "hindsight"]
"belief.likelihood" = ["progress", "seed"]
"""


def test_pool_in_process_and_ray_give_identical_rows(tmp_path: Path) -> None:
    spec = write_spec(tmp_path, SPEC)
    pool = run_sweep(spec, tmp_path / "pool.csv", workers=2, progress=False)
    run_sweep(spec, tmp_path / "inline.csv", workers=1, progress=False)
    ray = run_sweep(spec, tmp_path / "ray.csv", backend=BackendKind.RAY, workers=2, progress=False)
    assert pool.spec_id == ray.spec_id and pool.episodes == ray.ran == 8
    rows = read_csv(tmp_path / "pool.csv")
    assert len(rows) == 8
    assert comparable(rows) == comparable(read_csv(tmp_path / "inline.csv"))
    assert comparable(rows) == comparable(read_csv(tmp_path / "ray.csv"))
    curves = {
        name: sorted((tmp_path / f"{name}.curves.jsonl").read_text().splitlines())
        for name in ("pool", "inline", "ray")
    }
    assert curves["pool"] == curves["inline"] == curves["ray"]


def test_a_ray_sweep_without_ray_is_one_line_before_anything_is_created(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Ray missing (its spec hidden, as when it is not installed): the extra is named in one
    line and no results file, curves or spec copy is written (before: all three, then the
    error after the first progress line)."""
    import importlib.util

    from sapomdp.cli import main

    real_find_spec = importlib.util.find_spec

    def without_ray(name: str, *args: object) -> object:
        return None if name == "ray" else real_find_spec(name, *args)

    monkeypatch.setattr(importlib.util, "find_spec", without_ray)
    out = tmp_path / "sweep" / "results.csv"
    assert main(["sweep", "example", "--backend", "ray", "--quiet", "--out", str(out)]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        "sapomdp sweep: error: --backend ray needs Ray: pip install 'sapomdp[ray]'"
    ]
    assert list(tmp_path.iterdir()) == []
