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
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]

_PR_SET_PDEATHSIG = 1
_libc = ctypes.CDLL(None, use_errno=True)


def die_with_parent() -> None:
    """``preexec_fn`` of every child: SIGKILL when its parent (the pytest process) dies."""
    _libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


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
