"""The live terminal display: rendered text of a snapshot, and ``sapomdp teleop --input
terminal`` driven in tmux (a real pseudo-terminal) — keys typed, the screen read back."""

from __future__ import annotations

import os
import subprocess
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from rich.console import Console
from tests.processes import HANG_CEILING_S

from sapomdp.teleop.keymap import TERMINAL_KEYMAP
from sapomdp.teleop.live_terminal import render_status
from sapomdp.teleop.status import SessionStatus

REPO = Path(__file__).resolve().parents[2]


def test_a_snapshot_renders_every_field() -> None:
    status = SessionStatus(
        belief={"bowl": 0.1, "spoon": 0.2, "lemon": 0.7},
        entropy_bits=1.157,
        ee_position=(0.5, 0.0, 1.0),
        mode="direct",
        episode=2,
        steps=14,
        last_input="+y (a)",
        event="over the lemon - g: grasp it",
        help_hint="h: help",
    )
    console = Console(record=True, width=80)
    console.print(render_status(status, TERMINAL_KEYMAP, show_help=True))
    text = console.export_text()
    for expected in (
        "episode 2, step 14",
        "lemon  0.70",
        "entropy   1.16 bits",
        "mode      direct",
        "x +0.500  y +0.000  z +1.000 m",
        "last input  +y (a)",
        "over the lemon - g: grasp it",
        "q      quit and write summary.json",
    ):
        assert expected in text, text


@pytest.fixture
def tmux(tmp_path: Path) -> Iterator[Callable[..., str]]:
    """``tmux -L <private server> ARGS`` (killed after the test); returns its stdout."""
    socket = f"sapomdp-test-{os.getpid()}"

    def run(*args: str) -> str:
        done = subprocess.run(
            ["tmux", "-L", socket, *args], capture_output=True, text=True, timeout=30, check=False
        )
        return done.stdout

    yield run
    run("kill-server")


def _wait_for(screen: Callable[[], str], predicate: Callable[[str], bool], what: str) -> str:
    deadline = time.monotonic() + HANG_CEILING_S
    while time.monotonic() < deadline:
        text = screen()
        if predicate(text):
            return text
        time.sleep(0.3)
    raise AssertionError(f"the screen never showed {what}:\n{screen()}")


@pytest.mark.slow
def test_the_terminal_session_shows_the_belief_live_in_tmux(
    tmux: Callable[..., str], tmp_path: Path
) -> None:
    out = tmp_path / "session"
    command = (
        f"cd {tmp_path} && PYTHONPATH={REPO / 'src'} python -m sapomdp.cli teleop"
        f" --input terminal --backend kinematic --set planner.kind=teleop --out {out}"
        f"; echo EXITED $?; sleep 60"
    )
    env_path = f"PATH={Path(os.sys.executable).parent}:{os.environ['PATH']}"
    tmux(
        "new-session",
        "-d",
        "-s",
        "live",
        "-x",
        "100",
        "-y",
        "30",
        f"env {env_path} sh -c '{command}'",
    )

    def screen() -> str:
        return tmux("capture-pane", "-p", "-t", "live")

    first = _wait_for(screen, lambda s: "bits" in s and "lemon" in s, "the belief")
    for name in ("bowl", "spoon", "lemon", "entropy", "bits", "mode      assisted", "h: help"):
        assert name in first, first
    assert "last input  none yet" in first
    tmux("send-keys", "-t", "live", "a")  # +y: held for teleop.hold_steps = 3 steps
    _wait_for(screen, lambda s: "last input  +y (a)" in s, "the key")
    moved = _wait_for(screen, lambda s: "y +0.030" in s, "the arm moving 3 cm in +y")
    assert moved != first and "x +0.500" in moved
    tmux("send-keys", "-t", "live", "w")
    _wait_for(screen, lambda s: "last input  +x (w)" in s and "x +0.530" in s, "3 cm in +x")
    tmux("send-keys", "-t", "live", " ")  # Space: toggle assistance
    _wait_for(screen, lambda s: "mode      direct" in s, "the mode change")
    tmux("send-keys", "-t", "live", "h")
    _wait_for(screen, lambda s: "quit and write summary.json" in s, "the help")
    tmux("send-keys", "-t", "live", "q")
    done = _wait_for(screen, lambda s: "EXITED" in s, "the exit")
    assert "EXITED 0" in done and "session recorded to" in done, done
    assert (out / "summary.json").exists() and (out / "inputs.jsonl").exists()
