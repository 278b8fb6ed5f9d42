"""Run a command as the leader of its process group and take the group down with the test.

``python tests/group_guard.py PARENT_PID -- COMMAND...`` (see :func:`tests.processes.guarded`):
the guard asks the kernel for SIGUSR1 when its parent (the pytest process) dies and answers it
by SIGKILLing its whole process group, grandchildren included (roscore's rosmaster and rosout,
which a parent-death signal on roscore alone would orphan). SIGINT and SIGTERM are forwarded to
the command, so a test still stops it as usual; the guard exits with the command's status.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys

_PR_SET_PDEATHSIG = 1


def main(argv: list[str]) -> int:
    parent, separator, *command = argv
    assert separator == "--" and command, "usage: group_guard.py PARENT_PID -- COMMAND..."

    def kill_group(signum: int, frame: object) -> None:
        os.killpg(os.getpgrp(), signal.SIGKILL)

    signal.signal(signal.SIGUSR1, kill_group)
    ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGUSR1, 0, 0, 0)
    if os.getppid() != int(parent):  # the test died before the request took effect
        kill_group(signal.SIGUSR1, None)
    child = subprocess.Popen(command)
    for forwarded in (signal.SIGINT, signal.SIGTERM):
        signal.signal(forwarded, lambda signum, frame: child.send_signal(signum))
    while True:
        try:
            code = child.wait()
            break
        except InterruptedError:
            continue
    return code if code >= 0 else 128 - code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
