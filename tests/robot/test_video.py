"""Belief tints, overlays and the MP4 writer (no OpenGL needed)."""

from __future__ import annotations

from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from sapomdp.robot.video import (
    TINT_LIKELY,
    TINT_UNLIKELY,
    EpisodeVideoWriter,
    belief_lines,
    belief_tint,
    draw_text_lines,
    open_episode_video,
)


def test_tint_interpolates_grey_to_green() -> None:
    assert belief_tint(0.0) == TINT_UNLIKELY
    assert np.allclose(belief_tint(1.0), TINT_LIKELY)
    mid = belief_tint(0.5)
    assert TINT_UNLIKELY[1] < mid[1] < TINT_LIKELY[1]
    assert belief_tint(7.0) == belief_tint(1.0)  # clipped


def test_belief_lines_list_every_object_and_entropy() -> None:
    lines = belief_lines({"bowl": 0.25, "lemon": 0.75}, 0.811, header="t = 1.0 s")
    assert lines == ["t = 1.0 s", "bowl   0.250", "lemon  0.750", "H(b) = 0.811 bits"]


def test_text_is_drawn_top_left() -> None:
    frame = np.full((120, 160, 3), 200, dtype=np.uint8)
    out = draw_text_lines(frame, ["bowl 0.5"])
    assert out.shape == frame.shape and out.dtype == np.uint8
    assert (out[:20, :60] != 200).any()  # box + text changed the corner
    assert (out[100:, 100:] == 200).all()  # and nothing else


def test_writer_frame_count_round_trips(tmp_path: Path) -> None:
    with EpisodeVideoWriter(tmp_path, fps=10.0) as writer:
        for i in range(12):
            writer.add(np.full((64, 96, 3), 20 * i, dtype=np.uint8))
    assert writer.frames_written == 12
    frames = np.stack(list(iio.imiter(tmp_path / "episode.mp4", plugin="FFMPEG")))
    assert frames.shape == (12, 64, 96, 3)
    meta = iio.immeta(tmp_path / "episode.mp4", plugin="FFMPEG")
    assert meta["fps"] == 10.0
    assert meta["codec"] == "h264"
    assert str(meta["pix_fmt"]).startswith("yuv420p")


def test_without_ffmpeg_the_video_is_skipped_with_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """No encoder (here: IMAGEIO_FFMPEG_EXE naming a missing file): the demo's video is skipped
    with one line instead of a traceback at the first frame; nothing is written."""
    monkeypatch.setenv("IMAGEIO_FFMPEG_EXE", str(tmp_path / "missing" / "ffmpeg"))
    writer, message = open_episode_video(tmp_path, 10.0)
    assert writer is None and "\n" not in message
    assert message.startswith("video skipped: no ffmpeg for the MP4: ") and "missing" in message
    assert list(tmp_path.iterdir()) == []
