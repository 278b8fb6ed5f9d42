"""Subprocesses that die with their test: each child leads its own process group (so the test can
signal it and everything it started, e.g. roscore's rosmaster and rosout), asks the kernel to
SIGKILL it when the pytest process dies (``PR_SET_PDEATHSIG``: even when pytest itself is
killed at a time limit), and is killed, group and all, when the test ends.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]

_PR_SET_PDEATHSIG = 1

#: How long a test waits for something a child must do: long enough only to end a hang (a child
#: that never answers), never a speed requirement; a loaded machine just takes longer.
HANG_CEILING_S = 300.0
_libc = ctypes.CDLL(None, use_errno=True)


def die_with_parent() -> None:
    """``preexec_fn`` of every child: SIGKILL when its parent (the pytest process) dies, and
    SIGINT at its default. A suite started in the background (``make test &`` from a script)
    inherits SIGINT ignored, as a non-interactive shell sets it for ``&``; Python keeps an
    ignored SIGINT, so the children sent SIGINT by the interrupt tests ran on until killed."""
    _libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def sapomdp_env(**extra: str) -> dict[str, str]:
    """The environment for a ``python -m sapomdp.cli`` child: this checkout's sources first."""
    path = os.pathsep.join(
        [str(REPO / "src"), str(REPO), *filter(None, [os.environ.get("PYTHONPATH")])]
    )
    return {**os.environ, "PYTHONPATH": path, "PYTHONUNBUFFERED": "1", **extra}


def kill_group(proc: subprocess.Popen[Any], timeout_s: float = 10.0) -> None:
    """SIGKILL ``proc``'s process group (it leads one) and reap ``proc``."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=timeout_s)


def stop_group(proc: subprocess.Popen[Any], grace_s: float = 10.0) -> None:
    """Ask ``proc``'s process group to stop (SIGTERM, as ``timeout`` does), then SIGKILL it if it
    has not within ``grace_s`` (rospy's tools may not end on SIGTERM on a loaded machine)."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGTERM)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=grace_s)
    kill_group(proc)


def wait_until(
    condition: Callable[[], bool],
    what: str,
    alive: Callable[[], bool] = lambda: True,
    ceiling_s: float = HANG_CEILING_S,
) -> None:
    """Poll ``condition`` until it holds; fail if ``alive()`` turns false first (a child died)
    or after ``ceiling_s`` (a hang, not slowness: see :data:`HANG_CEILING_S`)."""
    ceiling = time.monotonic() + ceiling_s
    while not condition():
        assert alive(), f"a child died while waiting for {what}"
        assert time.monotonic() < ceiling, f"no {what} after {ceiling_s:.0f} s"
        time.sleep(0.1)


@contextlib.contextmanager
def group_process(argv: Sequence[str], **popen: Any) -> Iterator[subprocess.Popen[Any]]:
    """``Popen(argv)`` in its own session, dying with pytest, its group killed on exit."""
    proc = subprocess.Popen(list(argv), start_new_session=True, preexec_fn=die_with_parent, **popen)
    try:
        yield proc
    finally:
        kill_group(proc)


def guarded(*command: str) -> list[str]:
    """``command`` under ``tests/group_guard.py``: for a command that starts children of its
    own (roscore, roslaunch), so that its whole group dies with pytest."""
    guard = Path(__file__).with_name("group_guard.py")
    return [sys.executable, str(guard), str(os.getpid()), "--", *command]


def sapomdp_argv(*args: str) -> list[str]:
    return [sys.executable, "-m", "sapomdp.cli", *args]
