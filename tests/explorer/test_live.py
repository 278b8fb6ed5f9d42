"""``--live``: a demo streams its steps to the web viewer as it runs; teleop resets start a
new recording; bad ``--live-*`` options are one line and status 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from sapomdp.assembly import run_config
from sapomdp.cli import main
from sapomdp.config import load
from sapomdp.explorer.live import LiveExplorer
from sapomdp.explorer.viewer import free_port
from tests.explorer.test_web_viewer import CLI, _check_explorer_page, _look


@pytest.mark.slow
def test_a_live_demo_shows_in_the_web_viewer(tmp_path: Path) -> None:
    process = subprocess.Popen(
        [sys.executable, "-c", CLI, "demo", "--backend", "kinematic", "--quiet", "--live",
         "--live-port", str(free_port()), "--live-seconds", "600", "--out", str(tmp_path / "run")],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert process.stderr is not None
        lines = [process.stderr.readline() for _ in range(2)]
        url_line = next((x for x in lines if "run explorer at" in x), "")
        assert "http://" in url_line, lines
        url = url_line.split(" at ", 1)[1].split()[0]
        while "keeps serving" not in (line := process.stderr.readline()):
            assert line, "the demo ended without serving"
        pixels, text = _look(url, tmp_path / "live.png")
    finally:
        process.kill()
        process.wait(timeout=30)
    _check_explorer_page(pixels, text)
    assert (tmp_path / "run" / "episode.jsonl").exists()  # recorded as without --live


def test_each_reset_starts_a_recording(tmp_path: Path) -> None:
    config = load(None, ['episode.backend="kinematic"', "episode.max_steps=4"])
    live = LiveExplorer(config, "test", 0)
    run_config(config, tmp_path / "a", observers=[live])
    run_config(config, tmp_path / "b", observers=[live])  # t starts again at 1
    assert live.episodes == 2


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--live-seconds", "5"], "--live-seconds goes with --live"),
        (["--live", "--live-port", "99999"], "--live-port 99999 must be in 0..65535"),
        (["--live", "--live-seconds", "-1"], "--live-seconds -1.0 must be > 0"),
    ],
)
def test_bad_live_options(
    args: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["demo", "--backend", "kinematic", "--out", str(tmp_path / "r"), *args]
    assert main(argv) == 2
    assert capsys.readouterr().err == f"sapomdp demo: error: {message}\n"


def test_a_teleop_replay_streams_live(tmp_path: Path) -> None:
    """``sapomdp teleop --input replay FILE --live``: served, recorded as without ``--live``."""
    from sapomdp.assembly import make_arm
    from sapomdp.teleop.devices import InputFrame
    from sapomdp.teleop.keymap import Action
    from sapomdp.teleop.session import TeleopSession

    config = load(None, ['episode.backend="kinematic"', 'planner.kind="hindsight"'])
    recorded = tmp_path / "recorded"
    session = TeleopSession(config, make_arm(config), recorded)
    for frame in [InputFrame((Action.MOVE_POS_Y,))] + [InputFrame()] * 5:
        session.apply(frame)
        session.step()
    session.close()
    replayed = tmp_path / "replayed"
    done = subprocess.run(
        [sys.executable, "-c", CLI, "teleop", "--input", "replay", str(recorded / "inputs.jsonl"),
         "--out", str(replayed), "--live", "--live-port", "0", "--live-seconds", "1"],
        capture_output=True, text=True, timeout=300, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "run explorer at http://127.0.0.1:" in done.stderr
    assert "keeps serving" in done.stderr
    episode = (replayed / "episode.jsonl").read_bytes()
    assert episode == (recorded / "episode.jsonl").read_bytes()
