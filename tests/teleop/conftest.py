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
from tests.processes import HANG_CEILING_S, die_with_parent, kill_group

REPO = Path(__file__).resolve().parents[2]

#: The screen of the issue's report (MuJoCo opens its window at 2/3 of it: 853 × 533).
SCREEN = "1280x800x24"


@pytest.fixture
def xvfb() -> Iterator[str]:
    """A fresh Xvfb display (``":N"``), stopped after the test. Xvfb picks a free display
    number itself (``-displayfd``), so parallel test workers never race for one; it dies with
    pytest (parent-death signal) and is killed with its test."""
    read_end, write_end = os.pipe()
    proc = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write_end), "-screen", "0", SCREEN, "-nolisten", "tcp"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        pass_fds=(write_end,),
        start_new_session=True,
        preexec_fn=die_with_parent,
    )
    os.close(write_end)
    try:
        with os.fdopen(read_end) as numbers:
            number = numbers.readline().strip()  # written once the display accepts clients
        assert number.isdigit(), f"Xvfb exited before it chose a display ({proc.poll()})"
        yield f":{number}"
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        finally:
            kill_group(proc)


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
    """The id of the first window whose title matches ``name`` (waits up to
    :data:`~tests.processes.HANG_CEILING_S`: only a window that never comes fails)."""
    deadline = time.monotonic() + HANG_CEILING_S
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
