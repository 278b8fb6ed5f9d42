"""Run the test suite beside CPU-bound processes: ``python scripts/test_under_load.py --hogs 2
-- PYTEST_ARGS...`` (``make test-loaded``).

Starts ``--hogs`` processes that spin on the CPU (each its own process group, killed when the
suite ends, and by the kernel if this script dies), runs ``python -m pytest PYTEST_ARGS``, stops
them, and prints the load average before and after and the suite's wall time. Exits with
pytest's status. The suite has no wall-clock assertions, so it must pass the same as on an idle
machine, only slower.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import os
import signal
import subprocess
import sys
import time

_PR_SET_PDEATHSIG = 1
SPIN = "while True: pass"


def _die_with_parent() -> None:
    ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


def _load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"{one:.2f} {five:.2f} {fifteen:.2f}"


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--hogs", type=int, default=2, help="CPU-bound processes (default 2)")
    parser.add_argument("pytest_args", nargs=argparse.REMAINDER, help="after --: pytest's")
    args = parser.parse_args(argv)
    if args.hogs < 0:
        parser.error(f"--hogs must be >= 0, got {args.hogs}")
    pytest_args = args.pytest_args[1:] if args.pytest_args[:1] == ["--"] else args.pytest_args
    hogs = [
        subprocess.Popen(
            [sys.executable, "-c", SPIN], start_new_session=True, preexec_fn=_die_with_parent
        )
        for _ in range(args.hogs)
    ]
    print(f"test-loaded: {args.hogs} CPU hogs; load before: {_load()}", flush=True)
    start = time.monotonic()
    try:
        status = subprocess.call([sys.executable, "-m", "pytest", *pytest_args])
    finally:
        for hog in hogs:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(hog.pid, signal.SIGKILL)
            hog.wait()
    print(
        f"test-loaded: pytest exit {status} in {time.monotonic() - start:.0f} s beside "
        f"{args.hogs} CPU hogs; load after: {_load()}",
        flush=True,
    )
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
