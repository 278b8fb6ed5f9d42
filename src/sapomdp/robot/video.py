"""Episode videos: belief-tinted frames with on-frame text, written as H.264 MP4.

- :func:`belief_tint` maps a goal probability to a colour, grey (p = 0) → green (p = 1).
- :func:`belief_lines` formats "name  p" per object and the entropy (bits) for the overlay.
- :func:`draw_text_lines` draws lines on a frame (Pillow, on a translucent dark box).
- :class:`EpisodeVideoWriter` writes ``DIR/episode.mp4`` with imageio-ffmpeg (H.264, yuv420p,
  ``fps = 1/dt``) from frames the arm renders; :func:`open_episode_video` first selects an
  OpenGL backend (:mod:`sapomdp.robot.gl_backend`) and returns ``None`` with a one-line message
  when there is none, so callers skip the video instead of crashing.
"""

from __future__ import annotations

import shutil
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sapomdp.autonomy.arm import RenderableArm
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.robot.gl_backend import select_gl_backend

#: Tint of an object the belief gives probability 0, and of one it gives probability 1 (RGBA).
TINT_UNLIKELY: tuple[float, float, float, float] = (0.55, 0.55, 0.55, 1.0)
TINT_LIKELY: tuple[float, float, float, float] = (0.05, 0.85, 0.15, 1.0)

VIDEO_NAME = "episode.mp4"


def belief_tint(probability: float) -> tuple[float, float, float, float]:
    """Linear interpolation grey → green by ``probability`` (clipped to [0, 1]); RGBA in [0, 1]."""
    p = float(np.clip(probability, 0.0, 1.0))
    r, g, b, a = (lo + p * (hi - lo) for lo, hi in zip(TINT_UNLIKELY, TINT_LIKELY, strict=True))
    return (r, g, b, a)


def belief_tints(belief: Mapping[str, float]) -> dict[str, tuple[float, float, float, float]]:
    """:func:`belief_tint` for every object of a ``name → probability`` belief."""
    return {name: belief_tint(p) for name, p in belief.items()}


def belief_lines(
    belief: Mapping[str, float], entropy_bits: float, header: str | None = None
) -> list[str]:
    """Overlay text: an optional header, one ``name  0.123`` line per object, then entropy."""
    lines = [header] if header else []
    width = max((len(n) for n in belief), default=0)
    lines += [f"{name:<{width}}  {p:5.3f}" for name, p in belief.items()]
    lines.append(f"H(b) = {entropy_bits:.3f} bits")
    return lines


@lru_cache(maxsize=4)
def _font(size: int) -> Any:
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def draw_text_lines(
    frame: NDArray[np.uint8], lines: list[str], size: int = 14
) -> NDArray[np.uint8]:
    """Return a copy of an RGB ``frame`` (H×W×3 uint8) with ``lines`` drawn top-left."""
    if not lines:
        return frame
    from PIL import Image, ImageDraw

    image = Image.fromarray(np.ascontiguousarray(frame), mode="RGB").convert("RGBA")
    overlay = Image.new("RGBA", image.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(overlay)
    font = _font(size)
    pad, step = 6, size + 4
    width = max(int(draw.textlength(line, font=font)) for line in lines)
    draw.rectangle((0, 0, width + 2 * pad, len(lines) * step + 2 * pad), fill=(0, 0, 0, 150))
    for i, line in enumerate(lines):
        draw.text((pad, pad + i * step), line, font=font, fill=(255, 255, 255, 255))
    return np.asarray(Image.alpha_composite(image, overlay).convert("RGB"), dtype=np.uint8)


class EpisodeVideoWriter:
    """Writes frames to ``directory/episode.mp4`` (H.264, yuv420p) at ``fps`` frames/s.

    Frames must all have the same even width and height. Use as a context manager or call
    :meth:`close`; :attr:`frames_written` counts the frames.
    """

    def __init__(self, directory: str | Path, fps: float) -> None:
        if not fps > 0:
            raise ValueError(f"fps must be > 0, got {fps}")
        self.path = Path(directory) / VIDEO_NAME
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fps = float(fps)
        self.frames_written = 0
        self._writer: Any = None

    def add(self, frame: NDArray[np.uint8]) -> None:
        """Append one RGB frame (H×W×3 uint8)."""
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise ValueError(f"expected an H×W×3 uint8 frame, got {frame.shape} {frame.dtype}")
        if self._writer is None:
            import imageio.v2 as imageio

            self._writer = imageio.get_writer(
                str(self.path),
                format="FFMPEG",
                mode="I",
                fps=self.fps,
                codec="libx264",
                pixelformat="yuv420p",
                macro_block_size=2,
                ffmpeg_log_level="error",
            )
        self._writer.append_data(frame)
        self.frames_written += 1

    def close(self) -> Path:
        """Finish the file and return its path. Idempotent."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        return self.path

    def __enter__(self) -> EpisodeVideoWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def _ffmpeg_problem() -> str | None:
    """Why the MP4 encoder cannot run (imageio-ffmpeg's binary, or ``IMAGEIO_FFMPEG_EXE``,
    missing or not executable), or ``None``."""
    try:
        import imageio_ffmpeg

        exe = imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError) as exc:
        return f"no ffmpeg for the MP4 ({exc}); pip install imageio-ffmpeg"
    if shutil.which(exe) is None:
        return f"no ffmpeg for the MP4: {exe} is not an executable (IMAGEIO_FFMPEG_EXE?)"
    return None


def open_episode_video(directory: str | Path, fps: float) -> tuple[EpisodeVideoWriter | None, str]:
    """An :class:`EpisodeVideoWriter` if offscreen rendering can work, plus a one-line message.

    Call before the arm is created (the OpenGL backend must be chosen before MuJoCo is
    imported). Returns ``(None, reason)`` when no backend works.
    """
    ffmpeg_problem = _ffmpeg_problem()
    if ffmpeg_problem is not None:
        return None, f"video skipped: {ffmpeg_problem}"
    selection = select_gl_backend()
    if not selection.available:
        return None, f"video skipped: {selection.message}"
    writer = EpisodeVideoWriter(directory, fps)
    return writer, f"video → {writer.path} ({selection.message})"


class VideoObserver:
    """A step observer for :func:`sapomdp.autonomy.episode.run_episode`: renders one frame per
    control step (objects tinted by the belief, belief and entropy drawn on the frame).

    Args:
        arm: the renderable arm the episode runs on.
        writer: where frames go; closed by :meth:`close`.
    """

    def __init__(self, arm: RenderableArm, writer: EpisodeVideoWriter) -> None:
        self.arm = arm
        self.writer = writer

    def on_step(self, record: StepRecord, loop: Any) -> None:
        """Render the state after ``record``; during a grasp the header names its phase."""
        if record.grasp_phase is not None:
            header = f"t = {record.time_s:.1f} s   grasp {record.grasp}: {record.grasp_phase}"
        else:
            header = f"t = {record.time_s:.1f} s   input: {record.operator_input}"
        lines = belief_lines(record.belief, record.entropy_bits, header=header)
        self.writer.add(self.arm.render_frame(belief_tints(record.belief), lines))

    def close(self) -> None:
        self.writer.close()
