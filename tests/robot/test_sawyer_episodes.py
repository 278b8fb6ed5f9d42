"""Headless shared-autonomy episodes on the simulated Sawyer (the paper's scenario)."""

from __future__ import annotations

import json
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from sapomdp.assembly import run_config
from sapomdp.autonomy.config import load_config
from sapomdp.autonomy.geometry import goal_points
from sapomdp.robot.sawyer import RobosuiteSawyerArm
from sapomdp.robot.video import EpisodeVideoWriter, VideoObserver

pytestmark = pytest.mark.slow


def _final_distance(
    config_path: Path,
    overrides: list[str],
    arm: RobosuiteSawyerArm,
    out: Path,
    goal: str,
    observers: tuple[VideoObserver, ...] = (),
) -> tuple[float, dict[str, object]]:
    config = load_config(config_path, ["episode.backend=robosuite", *overrides])
    result = run_config(config, out, arm=arm, observers=observers)
    goals = goal_points(config)
    final = np.array(result.records[-1].ee_position)
    index = config.object_names.index(goal)
    return float(np.linalg.norm(final - goals[index])), result.summary.to_json()


def test_switching_operator_ends_at_the_lemon(
    sawyer: RobosuiteSawyerArm, paper_config_path: Path, tmp_path: Path
) -> None:
    writer = EpisodeVideoWriter(tmp_path, fps=10.0)
    distance, summary = _final_distance(
        paper_config_path,
        ["operator.kind=switching"],
        sawyer,
        tmp_path,
        "lemon",
        (VideoObserver(sawyer, writer),),
    )
    assert summary["reached"] == "lemon" and summary["success"]
    assert distance < 0.02
    assert summary["backend"] == "robosuite"
    steps = [json.loads(line) for line in (tmp_path / "episode.jsonl").read_text().splitlines()]
    assert len(steps) == summary["steps"]
    assert steps[-1]["belief"]["lemon"] > 0.9
    # The video has one decodable frame per control step.
    frames = list(iio.imiter(tmp_path / "episode.mp4", plugin="FFMPEG"))
    assert len(frames) == summary["steps"] == writer.frames_written
    assert frames[0].shape == (240, 320, 3)


def test_silent_operator_ends_at_the_bowl(
    sawyer: RobosuiteSawyerArm, paper_config_path: Path, tmp_path: Path
) -> None:
    distance, summary = _final_distance(
        paper_config_path, ["operator.kind=silent"], sawyer, tmp_path, "bowl"
    )
    assert summary["reached"] == "bowl" and summary["success"]
    assert distance < 0.02
