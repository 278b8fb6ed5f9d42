"""An interrupted ``sapomdp demo`` (a real process, a real SIGINT or SIGTERM) ends as a valid run
directory: ``summary.json`` marked interrupted with the steps done, the figures, a playable
video; the exporters accept it and say it was interrupted; "sapomdp demo: interrupted" is a line
of its own, not glued to the ``\\r`` progress line."""

from __future__ import annotations

import json
import signal
import subprocess
import time
from pathlib import Path

import imageio.v3 as iio
import pytest
from tests.processes import HANG_CEILING_S, group_process, sapomdp_argv, sapomdp_env

#: A demo that never ends on its own: nobody presses, direct teleop grasps only on request.
ENDLESS = ("--operator", "silent", "--planner", "teleop", "--set", "episode.max_steps=1000000")


def _steps(run: Path) -> int:
    episode = run / "episode.jsonl"
    return episode.read_text(encoding="utf-8").count("\n") if episode.exists() else 0


def _interrupt_after(
    argv: list[str], run: Path, steps: int, signum: int, log: Path
) -> tuple[int, str, str]:
    """Start ``argv``, send ``signum`` to it once ``run`` has ``steps`` steps; its exit
    status, stdout and stderr."""
    with (
        log.with_suffix(".out").open("w+") as out,
        log.with_suffix(".err").open("w+") as err,
        group_process(argv, stdout=out, stderr=err, env=sapomdp_env()) as proc,
    ):
        while _steps(run) < steps:
            assert proc.poll() is None, log.with_suffix(".err").read_text()
            time.sleep(0.1)
        proc.send_signal(signum)
        status = proc.wait(timeout=HANG_CEILING_S)  # only a hang: at load 30 it took > 120 s
        out.seek(0)
        err.seek(0)
        return status, out.read(), err.read()


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_an_interrupted_demo_is_a_valid_run_directory_the_exporters_accept(
    signum: int, tmp_path: Path
) -> None:
    run = tmp_path / "run"
    argv = sapomdp_argv("demo", "--backend", "kinematic", *ENDLESS, "--out", str(run))
    status, out, err = _interrupt_after(argv, run, 30, signum, tmp_path / "demo")
    assert status == 130, err
    assert "Traceback" not in err
    assert err.split("\n")[-2] == "sapomdp demo: interrupted", repr(err[-300:])
    summary = json.loads((run / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["success"] is False
    assert summary["steps"] == _steps(run) >= 30
    assert f"interrupted: true  (after {summary['steps']} steps" in out
    for figure in ("belief.png", "entropy.png", "cross_entropy.png", "belief_over_time.png"):
        assert (run / figure).stat().st_size > 0, figure
    bag = subprocess.run(
        sapomdp_argv("export-bag", str(run), "--out", str(tmp_path / "episode.bag")),
        capture_output=True, text=True, env=sapomdp_env(), timeout=300, check=False,
    )  # fmt: skip
    assert bag.returncode == 0, bag.stderr
    assert f"(an interrupted run: its {summary['steps']} steps done)" in bag.stdout
    dataset = subprocess.run(
        sapomdp_argv("export-dataset", str(run), "--format", "robomimic", "--out",
                     str(tmp_path / "rm")),
        capture_output=True, text=True, env=sapomdp_env(), timeout=300, check=False,
    )  # fmt: skip
    assert dataset.returncode == 0, dataset.stderr
    assert f"1 episodes, {summary['steps']} steps, 1 interrupted (exported as truncated)" in (
        dataset.stdout
    )


@pytest.mark.slow
def test_an_interrupted_sawyer_demo_keeps_a_playable_video(tmp_path: Path) -> None:
    """The Sawyer with its offscreen video (osmesa here): one frame per step done."""
    run = tmp_path / "run"
    argv = sapomdp_argv("demo", *ENDLESS, "--out", str(run))
    status, _, err = _interrupt_after(argv, run, 15, signal.SIGINT, tmp_path / "demo")
    assert status == 130, err
    summary = json.loads((run / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["backend"] == "robosuite"
    frames = sum(1 for _ in iio.imiter(run / "episode.mp4", plugin="FFMPEG"))
    assert frames == summary["steps"] == _steps(run)
    assert (run / "belief_over_time.png").exists()
