"""A sweep killed with SIGKILL midway loses nothing and duplicates nothing when rerun."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from sapomdp.cli import main
from sapomdp.experiments.results import curves_path
from sapomdp.experiments.sweep import run_sweep
from tests.experiments.conftest import cli_command, cli_env, comparable, read_csv, write_spec
from tests.processes import HANG_CEILING_S, die_with_parent

# POMCP with a small simulation budget, 40 steps at most: ~0.5 s per episode, 8 episodes.
SPEC = """
scenario = "paper"
repetitions = 4
[set]
"planner.kind" = "pomcp"
"episode.max_steps" = 40
[grid]
"planner.budget_simulations" = [8, 12]
"""
N = 8


def _data_lines(path: Path) -> int:
    if not path.exists():
        return 0
    return max(0, path.read_text(encoding="utf-8").count("\n") - 1)


def test_sigkill_midway_then_resume_gives_exactly_the_uninterrupted_results(
    tmp_path: Path,
) -> None:
    spec = write_spec(tmp_path, SPEC)
    out = tmp_path / "killed" / "results.csv"
    proc = subprocess.Popen(
        cli_command("sweep", str(spec), "--out", str(out), "--workers", "1", "--quiet"),
        env=cli_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
        preexec_fn=die_with_parent,
    )
    try:
        deadline = time.monotonic() + HANG_CEILING_S
        while _data_lines(out) < 2 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert proc.poll() is None, "the sweep finished before it could be killed"
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
        if proc.stderr is not None:
            proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL
    partial = read_csv(out)
    assert 2 <= len(partial) < N

    resumed_rows: list[dict[str, object]] = []
    outcome = run_sweep(spec, out, workers=1, progress=False, on_row=resumed_rows.append)
    assert outcome.skipped == len(partial)
    assert outcome.ran == N - len(partial) == len(resumed_rows)
    final = read_csv(out)
    keys = [(r["config_id"], r["seed"]) for r in final]
    assert len(keys) == len(set(keys)) == N
    assert final[: len(partial)] == partial  # nothing rewritten

    curves = [json.loads(x) for x in curves_path(out).read_text().splitlines()]
    assert sorted((c["config_id"], str(c["seed"])) for c in curves) == sorted(keys)

    fresh = tmp_path / "fresh" / "results.csv"
    run_sweep(spec, fresh, workers=1, progress=False)
    assert comparable(final) == comparable(read_csv(fresh))

    # A third run has nothing left to do.
    again = run_sweep(spec, out, workers=1, progress=False)
    assert again.ran == 0 and again.skipped == N


def test_half_written_lines_are_cut_and_rerun(tmp_path: Path) -> None:
    spec = write_spec(
        tmp_path,
        'scenario = "paper"\nrepetitions = 3\n[grid]\n"planner.kind" = ["teleop", "blend"]\n',
    )
    out = tmp_path / "results.csv"
    run_sweep(spec, out, workers=1, progress=False)
    complete = read_csv(out)
    # Simulate a kill mid-append: drop the last row, leave half of it, and an orphan curve.
    text = out.read_text()
    lines = text.splitlines(keepends=True)
    out.write_text("".join(lines[:-1]) + lines[-1][:25])
    with curves_path(out).open("a") as f:
        f.write('{"spec_id": "x", "config_id": "c", "se')
    outcome = run_sweep(spec, out, workers=1, progress=False)
    assert outcome.ran == 1
    assert comparable(read_csv(out)) == comparable(complete)
    assert len(curves_path(out).read_text().splitlines()) == 6


def test_results_of_another_spec_are_refused_on_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "results.csv"
    first = write_spec(
        tmp_path, 'scenario = "paper"\n[grid]\n"planner.kind" = ["teleop"]\n', "a.toml"
    )
    second = write_spec(
        tmp_path, 'scenario = "clutter"\n[grid]\n"planner.kind" = ["teleop"]\n', "b.toml"
    )
    assert main(["sweep", str(first), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    before = out.read_text()
    capsys.readouterr()
    assert main(["sweep", str(second), "--out", str(out), "--workers", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "holds results of a different sweep spec" in err
    assert out.read_text() == before
