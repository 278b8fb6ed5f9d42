"""The explorer in Rerun's web viewer, served by ``sapomdp view`` and looked at in headless
chromium (software WebGL): the page shows the scene and the belief plot, not an empty page —
checked by the panel titles (tesseract OCR) and the colours of the scene and the plot."""

from __future__ import annotations

import contextlib
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from sapomdp.cli import main
from sapomdp.explorer.viewer import free_port
from tests.explorer.chromium import HeadlessChromium

#: headless chromium loading a WebAssembly viewer with software WebGL
pytestmark = pytest.mark.slow

#: Panel titles the explorer's layout shows.
TITLES = ("Scene", "Belief history", "Entropy")
#: Screenshots to try while the viewer loads (WebAssembly on a loaded 2-core machine).
ATTEMPTS = 60
POLL_S = 3.0
CLI = "import sys; from sapomdp.cli import main; sys.exit(main(sys.argv[1:]))"


@contextlib.contextmanager
def serving(target: Path, expect: str) -> Iterator[str]:
    """``sapomdp view TARGET`` in a subprocess (killed on exit); yields the web viewer's URL
    from its first line, which must contain ``expect``."""
    process = subprocess.Popen(
        [sys.executable, "-c", CLI, "view", str(target), "--port", str(free_port()),
         "--serve-seconds", "600"],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
    )  # fmt: skip
    try:
        assert process.stdout is not None
        line = process.stdout.readline()
        assert expect in line and "http://" in line, f"sapomdp view printed {line!r}"
        yield line.split(" at ", 1)[1].split()[0]
    finally:
        process.kill()
        process.wait(timeout=30)


def _ocr(png: Path) -> str:
    """Text tesseract reads in the screenshot, upscaled 2× for the small UI font."""
    big = png.with_suffix(".x2.png")
    with Image.open(png) as image:
        image.resize((image.width * 2, image.height * 2), Image.Resampling.LANCZOS).save(big)
    done = subprocess.run(
        ["tesseract", str(big), "stdout"], capture_output=True, text=True, timeout=120, check=True
    )
    return done.stdout


def _pixels(png: Path) -> np.ndarray:
    with Image.open(png) as image:
        return np.asarray(image.convert("RGB"), dtype=np.int16)


def _scene_and_plot(pixels: np.ndarray) -> tuple[int, int, int]:
    """Pixels of belief-red and of path-blue in the scene panel (left column), and coloured
    pixels in the belief history plot (middle column, middle third of the height)."""
    height, width, _ = pixels.shape
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    third, body = width // 3, slice(60, height - 60)
    red = (r > 150) & (g < 130) & (b < 130)
    blue = (b > 140) & (r < 90) & (g > 80) & (g < 160)
    saturated = (pixels.max(axis=2) - pixels.min(axis=2)) > 60
    plot = saturated[height // 3 : 2 * height // 3, third : 2 * third]
    return int(red[body, :third].sum()), int(blue[body, :third].sum()), int(plot.sum())


def _camera_pixels(pixels: np.ndarray) -> int:
    """Coloured pixels in the camera panel (left column, lower half): the Sawyer's frame, not
    the panel's loading dots."""
    height, width, _ = pixels.shape
    camera = pixels[int(0.52 * height) : int(0.95 * height), : width // 3]
    return int(((camera.max(axis=2) - camera.min(axis=2)) > 60).sum())


def _look(url: str, out: Path) -> tuple[np.ndarray, str]:
    """Screenshot ``url`` until the scene and the plot show and every panel title reads (or the
    attempts run out); the last image (RGB) and the text OCR reads in it. The titles are waited
    for too: at load 30 a live page was read with a title half drawn ('ene (workspace')."""
    text = ""
    with HeadlessChromium() as browser:
        browser.open(url)
        for _ in range(ATTEMPTS):
            time.sleep(POLL_S)
            red, blue, plot = _scene_and_plot(_pixels(browser.screenshot(out)))
            if red > 200 and blue > 50 and plot > 300:
                time.sleep(POLL_S)  # let the panels draw what arrived with the first data
                browser.screenshot(out)
                text = _ocr(out)
                if all(title in text for title in TITLES):
                    break
    return _pixels(out), text or _ocr(out)


def _check_explorer_page(pixels: np.ndarray, text: str) -> None:
    for title in TITLES:
        assert title in text, f"{title!r} not on the page; OCR read: {text[:400]!r}"
    red, blue, plot = _scene_and_plot(pixels)
    assert red > 200, "no belief-coloured object in the scene panel"
    assert blue > 50, "no end-effector path in the scene panel"
    assert plot > 300, "the belief history plot has no lines"
    assert pixels.std() > 20, "an empty page"


def test_the_web_viewer_shows_scene_and_belief(demo_run: Path, tmp_path: Path) -> None:
    with serving(demo_run, "1 episode(s) at") as url:
        pixels, text = _look(url, tmp_path / "explorer.png")
    _check_explorer_page(pixels, text)


def test_a_saved_recording_reopens_in_the_web_viewer(demo_run: Path, tmp_path: Path) -> None:
    saved = tmp_path / "demo.rrd"
    assert main(["view", str(demo_run), "--save", str(saved)]) == 0
    with serving(saved, "1 recording(s) at") as url:
        pixels, text = _look(url, tmp_path / "reopened.png")
    _check_explorer_page(pixels, text)
