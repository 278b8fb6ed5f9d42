"""The suite's children die with it: a process that stands in for pytest starts a guarded group
(a shell with two grandchildren, as roscore has rosmaster and rosout) and a parent-death child,
and is then SIGKILLed, as a pytest killed at a time limit is; every one of them goes."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from tests.processes import REPO, die_with_parent

PYTEST_STAND_IN = """
import subprocess, sys, time
sys.path.insert(0, sys.argv[1])
from tests.processes import die_with_parent, guarded
group = subprocess.Popen(guarded("bash", "-c", "sleep 300 & sleep 300 & wait"),
                         start_new_session=True)
child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(300)"],
                         start_new_session=True, preexec_fn=die_with_parent)
print(group.pid, child.pid, flush=True)
time.sleep(300)
"""


def _members(pgid: int) -> list[int]:
    """Live processes of the process group ``pgid`` (zombies do not count)."""
    pids = []
    for status in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = status.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        state, group = fields[0], int(fields[2])
        if group == pgid and state != "Z":
            pids.append(int(status.parent.name))
    return pids


def test_a_killed_test_process_takes_its_children_and_grandchildren_along() -> None:
    stand_in = subprocess.Popen(
        [sys.executable, "-c", PYTEST_STAND_IN, str(REPO)],
        stdout=subprocess.PIPE, text=True, start_new_session=True, preexec_fn=die_with_parent,
    )  # fmt: skip
    assert stand_in.stdout is not None
    group, child = (int(p) for p in stand_in.stdout.readline().split())
    deadline = time.monotonic() + 60
    while len(_members(group)) < 4:  # the guard, bash and its two sleeps
        assert time.monotonic() < deadline, _members(group)
        time.sleep(0.1)
    os.kill(stand_in.pid, signal.SIGKILL)
    stand_in.wait()
    deadline = time.monotonic() + 60
    while _members(group) or _members(child):
        assert time.monotonic() < deadline, (_members(group), _members(child))
        time.sleep(0.1)
