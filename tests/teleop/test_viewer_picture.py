"""What a person sees in the ``sapomdp teleop`` viewer under Xvfb: screenshots (xwd + ImageMagick)
while xdotool presses keys, checked by pixel and read back with tesseract OCR."""

from __future__ import annotations

import re
import subprocess
import sys
import time
from collections.abc import Callable
from difflib import SequenceMatcher
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray
from tests.processes import HANG_CEILING_S, die_with_parent, kill_group
from tests.teleop.conftest import screenshot, teleop_env, viewer_window, xdotool

pytestmark = pytest.mark.slow

#: This test looks at the picture while the arm moves: the robot assists from the
#: first step, as before teleop's default became waiting for the person (that default:
#: tests/commands/test_teleop_arguments.py and tests/teleop/test_session.py). Waiting, a loaded
#: machine's few control steps between the screenshots move the arm too little to measure.
ASSIST_FROM_START = ("--set", 'arbitration.assist_from="start"')


def red_mask(rgb: NDArray[np.uint8]) -> NDArray[np.bool_]:
    """Pixels of the Sawyer's red links (nothing else in the scene is saturated red)."""
    r, g, b = (rgb[..., i].astype(np.int32) for i in range(3))
    return (r > 110) & (r > 2 * g + 20) & (r > 2 * b + 20)


def bbox(mask: NDArray[np.bool_]) -> tuple[int, int, int, int]:
    """(top, bottom, left, right) of the true pixels, inclusive."""
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    return int(rows[0]), int(rows[-1]), int(cols[0]), int(cols[-1])


def ocr(image: Path, crop: str, work: Path) -> str:
    """Text tesseract reads in the ``crop`` (ImageMagick geometry) of ``image``: enlarged 4×,
    made black on white (the labels are white on black) at two thresholds, thickened a little,
    each read as a block of text and as sparse text; the four readings joined (the label font
    is small: each threshold misreads some letters, and each way of segmenting some lines — as
    a block, "lemon" beside its row of bar dots was read "perro" on a still frame in a suite
    run; as sparse text, the help's last word was missed)."""
    readings = []
    for threshold in ("50%", "75%"):
        prepared = work / f"{image.stem}-ocr-{threshold[:2]}.png"
        subprocess.run(
            [
                "convert",
                str(image),
                "-crop",
                crop,
                "+repage",
                "-colorspace",
                "Gray",
                "-resize",
                "400%",
                "-threshold",
                threshold,
                "-negate",
                "-morphology",
                "Erode",
                "Disk:1",
                str(prepared),
            ],
            check=True,
            timeout=60,
        )
        for segmentation in ("6", "11"):  # a uniform block of text; sparse text
            out = subprocess.run(
                ["tesseract", str(prepared), "-", "--psm", segmentation],
                capture_output=True,
                text=True,
                check=True,
                timeout=60,
            )
            readings.append(out.stdout.lower())
    return "\n".join(readings)


PANEL_WORDS = ("bowl", "spoon", "lemon", "bits", "assisted", "input")


def reads(word: str, text: str) -> bool:
    """``word`` is among the OCR ``text``'s words, allowing one or two misread letters (the
    label font is about 9 px high: tesseract reads "m" as "rn", "o" as "a" now and then)."""
    tokens = re.findall(r"[a-z]+", text)
    return any(SequenceMatcher(None, word, token).ratio() >= 0.7 for token in tokens)


def assert_arm_in_frame(
    rgb: NDArray[np.uint8], min_share: float = 0.005
) -> tuple[int, int, int, int]:
    """The arm's red links cover at least ``min_share`` of the picture and do not run off its
    edges."""
    mask = red_mask(rgb)
    h, w = mask.shape
    assert mask.mean() > min_share, f"only {mask.mean():.2%} of the picture is arm-red"
    top, bottom, left, right = bbox(mask)
    assert top > 0 and left > 0 and bottom < h - 1 and right < w - 1, (top, bottom, left, right)
    return top, bottom, left, right


def _drawn_at(height: int, width: int) -> Callable[[NDArray[np.uint8]], bool]:
    """Ready once the window has this size *and* the session has redrawn at it. Right after a
    resize X shows the old, smaller frame with the rest black (a band along the bottom), and
    the viewer may draw one frame at the new size before the session has refitted the camera
    and placed the panel again (no white panel text in the top-left corner: measured 0.2 % of
    that corner's pixels then, 5.5 % once redrawn)."""

    def ready(rgb: NDArray[np.uint8]) -> bool:
        panel_text = (rgb[:200, :250] > 245).all(axis=2).mean()
        return rgb.shape[:2] == (height, width) and bool(rgb[-8:].any()) and panel_text > 0.02

    return ready


def shot_when(
    display: str,
    window: str,
    path: Path,
    ready: Callable[[NDArray[np.uint8]], bool],
    app: subprocess.Popen[str],
    timeout_s: float = HANG_CEILING_S,
) -> NDArray[np.uint8]:
    """Screenshots of ``window`` until one satisfies ``ready`` (the machine may be busy: the
    viewer draws what the last sync copied, a little later); fails at once if the viewer
    ``app`` has exited, else after ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while True:
        assert app.poll() is None, (
            f"{path.name}: the viewer exited (status {app.returncode}) before the picture was ready"
        )
        try:
            rgb = screenshot(display, window, path)
        except subprocess.CalledProcessError:  # xwd of a window being resized (seen at load 30)
            assert time.monotonic() < deadline, f"{path.name}: xwd never captured the window"
            time.sleep(0.3)
            continue
        if ready(rgb):
            return rgb
        assert time.monotonic() < deadline, f"{path.name}: the picture never got ready"
        time.sleep(0.3)


def framed(rgb: NDArray[np.uint8]) -> bool:
    """The arm is in the picture (the operator's view, not MuJoCo's default camera)."""
    return bool(red_mask(rgb).mean() > 0.005)


def test_viewer_picture_shows_the_arm_moving_and_a_readable_overlay(
    xvfb: str, tmp_path: Path
) -> None:
    out = tmp_path / "session"
    app = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sapomdp.commands.teleop",
            "--out",
            str(out),
            "--max-seconds",
            str(2 * HANG_CEILING_S),  # a ceiling only: the test quits the session itself
            *ASSIST_FROM_START,
        ],
        env=teleop_env(xvfb),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=die_with_parent,
    )
    try:
        window = viewer_window(xvfb, app, name="MuJoCo :")  # titled once the model is loaded
        xdotool(xvfb, "windowfocus", "--sync", window)
        before = shot_when(xvfb, window, tmp_path / "before.png", framed, app)
        for _ in range(8):  # +y, toward the spoon
            xdotool(xvfb, "key", "KP_4")
            time.sleep(0.2)
        panel = ""

        def shows_panel(rgb: NDArray[np.uint8]) -> bool:
            nonlocal panel
            h, w = rgb.shape[:2]
            panel = ocr(tmp_path / "after.png", f"{w * 3 // 4}x{h // 2}+0+0", tmp_path)
            return all(reads(word, panel) for word in PANEL_WORDS)

        after = shot_when(xvfb, window, tmp_path / "after.png", shows_panel, app)
        xdotool(xvfb, "key", "KP_Divide")  # help on
        w = after.shape[1]
        help_text = ""

        def shows_help(rgb: NDArray[np.uint8]) -> bool:
            nonlocal help_text
            # the left third: clear of the white table top behind the longer help lines
            help_text = ocr(tmp_path / "help.png", f"{w // 3}x{rgb.shape[0]}+0+0", tmp_path)
            return all(reads(w, help_text) for w in ("reset", "hide", "help", "quit", "summary"))

        shot_when(xvfb, window, tmp_path / "help.png", shows_help, app)
        xdotool(xvfb, "windowsize", "--sync", window, "480", "640")  # narrow, portrait
        narrow = shot_when(xvfb, window, tmp_path / "narrow.png", _drawn_at(640, 480), app)
        xdotool(xvfb, "key", "KP_Subtract")
        stdout, stderr = app.communicate(timeout=60)
    finally:
        if app.poll() is None:
            kill_group(app)
            app.communicate()
    assert app.returncode == 0, stderr

    # The arm is in frame, and the picture changed where it moved (not all over).
    box = assert_arm_in_frame(before)
    assert_arm_in_frame(after)
    changed = (np.abs(before.astype(np.int32) - after.astype(np.int32)).max(axis=2)) > 40
    assert 0.002 < changed.mean() < 0.3, f"{changed.mean():.2%} of the pixels changed"
    arm_region = np.zeros_like(changed)
    arm_region[box[0] : box[1] + 1, box[2] : box[3] + 1] = True
    assert (changed & arm_region).sum() > 0.3 * (changed & ~arm_region).sum()

    # The overlay was machine-readable (belief per object, entropy in bits, mode, last input:
    # shot_when waited for it) and showed the last key.
    assert reads("keypad", panel), panel
    assert reads("toward", help_text), help_text

    # Resized to a narrow window, the camera is fitted again: the arm stays in frame.
    assert narrow.shape[:2] == (640, 480)
    # The portrait window fits the whole table from farther away, so the arm is smaller there:
    # 0.45 % (lifted after grasping the spoon) to 0.52 % of the picture, against 1.2-1.3 % in
    # the full-size window.
    assert_arm_in_frame(narrow, min_share=0.003)
    assert reads("bits", ocr(tmp_path / "narrow.png", "480x320+0+0", tmp_path))

    # The picture kept updating (not frozen): the shots above saw four different pictures, so
    # the viewer drew at least four frames, and it reports its rate. The rate itself is not
    # checked: it is the machine's (10 frames/s idle; 1.2 frames/s at load 30 on 2 cores).
    drawn = re.search(r"viewer: (\d+) frames in [\d.]+ s \([\d.]+ frames/s\)", stdout)
    assert drawn is not None, stdout
    assert int(drawn.group(1)) >= 4, drawn.group(0)


#: The post-grasp line's words, its last ones included ("... keypad -: new episode, q: quit").
POST_GRASP_WORDS = ("grasped", "lifted", "lemon", "keypad", "new", "episode", "quit")


def test_the_post_grasp_line_fits_a_narrow_window(xvfb: str, tmp_path: Path) -> None:
    """Grasp the lemon from over it in a 480 px wide window: the whole post-grasp line (what
    happened, then the keys for a new episode and quit) is on the screen, wrapped, and read
    back by OCR up to its last word."""
    app = subprocess.Popen(
        [sys.executable, "-m", "sapomdp.commands.teleop", "--out", str(tmp_path / "session"),
         "--max-seconds", str(2 * HANG_CEILING_S),  # a ceiling: the test quits it
         "--set", "scene.ee_start=[0.7, 0.16, 0.88]"],
        env=teleop_env(xvfb), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True, preexec_fn=die_with_parent,
    )  # fmt: skip
    try:
        window = viewer_window(xvfb, app, name="MuJoCo :")
        xdotool(xvfb, "windowsize", "--sync", window, "480", "640")
        shot_when(xvfb, window, tmp_path / "narrow.png", _drawn_at(640, 480), app)
        xdotool(xvfb, "windowfocus", "--sync", window)
        xdotool(xvfb, "key", "KP_Enter")
        panel = ""

        def grasped(rgb: NDArray[np.uint8]) -> bool:
            nonlocal panel
            panel = ocr(
                tmp_path / "grasped.png", f"{rgb.shape[1]}x{rgb.shape[0] // 2}+0+0", tmp_path
            )
            # every word of the post-grasp line: OCR's tolerance also reads the mid-grasp
            # "grasping the lemon: lift..." as "grasped"/"lifted" (seen in a suite run)
            return all(reads(w, panel) for w in POST_GRASP_WORDS)

        shot_when(xvfb, window, tmp_path / "grasped.png", grasped, app)
        xdotool(xvfb, "key", "KP_Subtract")
        app.communicate(timeout=60)
    finally:
        kill_group(app)
    assert app.returncode == 0
    for word in POST_GRASP_WORDS:
        assert reads(word, panel), (word, panel)
