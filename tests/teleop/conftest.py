"""Fixtures for the viewer tests: a private Xvfb display, xdotool, and window screenshots."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

REPO = Path(__file__).resolve().parents[2]

#: The screen of the issue's report (MuJoCo opens its window at 2/3 of it: 853 × 533).
SCREEN = "1280x800x24"


def _free_display() -> int:
    for n in range(90, 400):
        if not Path(f"/tmp/.X{n}-lock").exists() and not Path(f"/tmp/.X11-unix/X{n}").exists():
            return n
    raise RuntimeError("no free X display number in 90..399")


@pytest.fixture
def xvfb() -> Iterator[str]:
    """A fresh Xvfb display (``":N"``), stopped after the test."""
    n = _free_display()
    proc = subprocess.Popen(
        ["Xvfb", f":{n}", "-screen", "0", SCREEN, "-nolisten", "tcp"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    socket = Path(f"/tmp/.X11-unix/X{n}")
    deadline = time.monotonic() + 20
    while not socket.exists():
        assert proc.poll() is None, "Xvfb exited"
        assert time.monotonic() < deadline, "Xvfb did not start"
        time.sleep(0.1)
    yield f":{n}"
    proc.terminate()
    proc.wait(timeout=10)


def xdotool(display: str, *args: str) -> str:
    """Run ``xdotool ARGS`` on ``display``; its stdout."""
    out = subprocess.run(
        ["xdotool", *args],
        env={**os.environ, "DISPLAY": display},
        capture_output=True,
        text=True,
        timeout=30,
        check=False,
    )
    return out.stdout.strip()


def teleop_env(display: str) -> dict[str, str]:
    """The environment ``sapomdp teleop`` runs in under ``display``."""
    return {
        **os.environ,
        "DISPLAY": display,
        "MUJOCO_GL": "glfw",
        "PYTHONPATH": str(REPO / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""),
    }


def viewer_window(display: str, app: subprocess.Popen[str], name: str = "MuJoCo") -> str:
    """The id of the first window whose title matches ``name`` (waits up to 90 s)."""
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:
        assert app.poll() is None, f"teleop exited early: {app.communicate()}"
        found = xdotool(display, "search", "--name", name)
        if found:
            return found.splitlines()[0]
        time.sleep(0.5)
    raise AssertionError(f"no window named {name!r} appeared")


def screenshot(display: str, window: str, path: Path) -> NDArray[np.uint8]:
    """Capture ``window`` with ``xwd | convert`` into the PNG ``path``; the RGB pixels."""
    from PIL import Image

    env = {**os.environ, "DISPLAY": display}
    xwd = subprocess.run(
        ["xwd", "-id", window, "-silent"], env=env, capture_output=True, check=True, timeout=30
    )
    subprocess.run(["convert", "xwd:-", f"png:{path}"], input=xwd.stdout, check=True, timeout=30)
    with Image.open(path) as image:
        return np.asarray(image.convert("RGB"), dtype=np.uint8)


def run_sapomdp(*args: str, timeout_s: float = 300.0) -> subprocess.CompletedProcess[str]:
    """``sapomdp ARGS`` from this checkout's sources, output captured."""
    return subprocess.run(
        [sys.executable, "-m", "sapomdp.cli", *args],
        env={**os.environ, "PYTHONPATH": str(REPO / "src")},
        capture_output=True,
        text=True,
        timeout=timeout_s,
        check=False,
    )
