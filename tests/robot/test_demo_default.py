"""``sapomdp demo`` with its defaults: the paper's scenario on the robosuite Sawyer, with video."""

from __future__ import annotations

import json
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from sapomdp.autonomy.geometry import goal_points
from sapomdp.cli import main
from sapomdp.config import load

PHASES = ["approach", "descend", "close", "lift"]


@pytest.mark.slow
def test_default_demo_reaches_the_lemon_on_the_sawyer_and_records_video(tmp_path: Path) -> None:
    """The paper's scenario (switching operator, POMCP) as ``sapomdp demo`` runs it by default:
    the grasp is decided in the loop at the lemon and the real physics picks it up, every
    grasp phase in order, one video frame per control step. (This was also a separate
    episode in tests/robot/test_sawyer_episodes.py, the same scenario run through
    ``run_config``; one run now checks both.)"""
    out = tmp_path / "run"
    assert main(["demo", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["backend"] == "robosuite"
    assert summary["success"] and summary["reached"] == "lemon"
    assert summary["grasped"] == "lemon" and summary["lift_height_m"] >= 0.05
    assert summary["final_belief"]["lemon"] >= 0.9
    steps = [json.loads(line) for line in (out / "episode.jsonl").read_text().splitlines()]
    assert len(steps) == summary["steps"]
    assert steps[-1]["belief"]["lemon"] > 0.9
    # The grasp was decided within 2 cm of the lemon's goal point.
    config = load(None)
    decided = next(s for s in steps if s["grasp"] is not None)
    lemon = goal_points(config)[config.object_names.index("lemon")]
    assert float(np.linalg.norm(np.array(decided["ee_position"]) - lemon)) <= 0.02 + 1e-9
    phases = [s["grasp_phase"] for s in steps if s["grasp_phase"] is not None]
    assert sorted(set(phases), key=PHASES.index) == PHASES  # every phase recorded, in order
    assert phases == sorted(phases, key=PHASES.index)
    # The video has one decodable frame per control step, the grasp's included.
    frames = list(iio.imiter(out / "episode.mp4", plugin="FFMPEG"))
    assert len(frames) == summary["steps"]
    assert frames[0].ndim == 3 and frames[0].shape[2] == 3
    # The lift shows: the picture changes between the closed gripper and the end of the lift.
    closed = max(i for i, s in enumerate(steps) if s["grasp_phase"] == "close")
    assert np.abs(frames[-1].astype(int) - frames[closed].astype(int)).mean() > 0.5


def test_no_video_flag(tmp_path: Path) -> None:
    out = tmp_path / "run"
    args = ["demo", "--out", str(out), "--quiet", "--no-video", "--set", "episode.max_steps=3"]
    assert main(args) == 0
    assert not (out / "episode.mp4").exists()
    assert len((out / "episode.jsonl").read_text().splitlines()) == 3
