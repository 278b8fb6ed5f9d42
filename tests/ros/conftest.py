"""A real ROS 1 master per test module, on a free port, with its own ROS_HOME.

Needs Debian's ``ros-core`` (``scripts/install-system-deps.sh`` installs it); no skipping.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
import xmlrpc.client
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.processes import HANG_CEILING_S, die_with_parent, guarded

REPO = Path(__file__).resolve().parents[2]
SRC = REPO / "src"


def free_port() -> int:
    with contextlib.closing(socket.socket(socket.AF_INET, socket.SOCK_STREAM)) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class RosMaster:
    """``roscore -p PORT`` as a child process group, restartable on the same port."""

    def __init__(self, port: int, home: Path) -> None:
        self.port = port
        self.home = home
        self.uri = f"http://127.0.0.1:{port}/"
        self.env = {
            **os.environ,
            "ROS_MASTER_URI": self.uri,
            "ROS_HOME": str(home),
            "ROS_LOG_DIR": str(home / "log"),
            "ROS_HOSTNAME": "127.0.0.1",
            "PYTHONPATH": os.pathsep.join(
                [str(SRC), str(REPO)] + [p for p in [os.environ.get("PYTHONPATH")] if p]
            ),
            "PYTHONUNBUFFERED": "1",
        }
        self.proc: subprocess.Popen[bytes] | None = None
        self.starts = 0

    def start(self, timeout_s: float = HANG_CEILING_S) -> None:
        self.starts += 1
        log = (self.home / f"roscore-{self.starts}.log").open("wb")
        self.proc = subprocess.Popen(
            guarded("roscore", "-p", str(self.port)),  # rosmaster and rosout die with pytest
            env=self.env,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            assert self.proc.poll() is None, f"roscore exited; see {log.name}"
            try:
                xmlrpc.client.ServerProxy(self.uri).getPid("/test")
                return
            except OSError:
                time.sleep(0.1)
        raise TimeoutError(f"roscore on port {self.port} did not come up in {timeout_s} s")

    def stop(self) -> None:
        if self.proc is None:
            return
        pgid = self.proc.pid  # its own session: the group id is its pid
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(pgid, signal.SIGKILL)
                self.proc.wait(timeout=5)
        with contextlib.suppress(ProcessLookupError):  # rosmaster/rosout left behind
            os.killpg(pgid, signal.SIGKILL)
        self.proc = None


@pytest.fixture(scope="module")
def ros_master(tmp_path_factory: pytest.TempPathFactory) -> Iterator[RosMaster]:
    home = tmp_path_factory.mktemp("ros_home")
    master = RosMaster(free_port(), home)
    master.start()
    try:
        yield master
    finally:
        master.stop()


class NodeProcess:
    """``sapomdp ros`` as a subprocess; output in ``log``."""

    def __init__(self, master: RosMaster, log: Path, *args: str) -> None:
        self.log = log
        self._out = log.open("wb")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "sapomdp.cli", "ros", *args],
            env=master.env,
            stdout=self._out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
            preexec_fn=die_with_parent,
        )

    def text(self) -> str:
        return self.log.read_text(errors="replace")

    def alive(self) -> bool:
        return self.proc.poll() is None

    def interrupt(self, timeout_s: float = 60.0) -> int:
        self.proc.send_signal(signal.SIGINT)
        return self.proc.wait(timeout=timeout_s)

    def kill(self) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait(timeout=5)
        self._out.close()


def run_probe(
    master: RosMaster, *args: str, timeout_s: float = HANG_CEILING_S
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(Path(__file__).with_name("probe.py")), *args],
        env=master.env,
        capture_output=True,
        text=True,
        timeout=timeout_s,
        check=False,
        start_new_session=True,
        preexec_fn=die_with_parent,
    )
