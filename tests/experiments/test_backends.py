"""The process pool, in-process and Ray backends give the same results for the same seeds.

Planning time and wall time (``planning_ms_*``, ``wall_time_s``) are excluded: they are the
only machine-dependent columns; POMCP runs on a simulation-count budget.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from sapomdp.experiments import backends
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


def test_a_local_ray_that_misses_rays_start_up_deadline_is_started_again(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Ray's node gives its raylet a fixed 30 s (a loaded run of this suite missed it). The
    deadline cannot be provoked on demand, so the first ``ray.init`` is made to raise Ray's own
    exception (its message verbatim); the second is the real one and the sweep runs on it."""
    import ray

    real_init = ray.init
    calls: list[int] = []

    def init_missing_the_deadline_once(*args: object, **kwargs: object) -> object:
        calls.append(1)
        if len(calls) == 1:
            raise Exception(
                "The current node timed out during startup. This could happen because some "
                "of the raylet failed to startup or the GCS has become overloaded."
            )
        return real_init(*args, **kwargs)

    monkeypatch.setattr(ray, "init", init_missing_the_deadline_once)
    # The injected miss takes one attempt: the real start keeps the attempts it has in use (at
    # load 30 two real starts in a row missed the deadline).
    monkeypatch.setattr(backends, "RAY_START_ATTEMPTS", backends.RAY_START_ATTEMPTS + 1)
    spec = write_spec(tmp_path, SPEC.replace('["pomcp", "hindsight"]', '["hindsight"]'))
    result = run_sweep(
        spec, tmp_path / "ray.csv", backend=BackendKind.RAY, workers=1, progress=False
    )
    assert len(calls) >= 2 and result.ran == 4
    assert f"starting it again (2 of {backends.RAY_START_ATTEMPTS})" in capsys.readouterr().err
