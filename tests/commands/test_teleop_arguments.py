"""``sapomdp teleop --max-seconds``: a positive, finite number of seconds, else one line and
exit status 2 (nothing started, nothing created)."""

from __future__ import annotations

from pathlib import Path

import pytest

from sapomdp.cli import main


@pytest.mark.parametrize("value", ["-1", "0", "nan", "inf", "-inf"])
def test_a_max_seconds_that_is_not_a_positive_duration_is_refused(
    value: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "session"
    argv = ["teleop", "--input", "terminal", "--backend", "kinematic", f"--max-seconds={value}"]
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        f"sapomdp teleop: error: --max-seconds must be a positive number of seconds, "
        f"got {float(value)}"
    ]
    assert not out.exists()


def test_teleop_waits_for_the_person_by_default(tmp_path: Path) -> None:
    """``sapomdp teleop --input terminal`` in a real terminal (a pty), nobody typing for 3 s:
    the session records ``assist_from = first_input``, the arm never moved and the belief is the
    prior at every step (before: the robot had grasped the bowl before the first key)."""
    import json
    import os
    import pty
    import subprocess
    import sys

    from tests.processes import die_with_parent, kill_group, sapomdp_env

    out = tmp_path / "session"
    master, slave = pty.openpty()
    proc = subprocess.Popen(
        [sys.executable, "-m", "sapomdp.cli", "teleop", "--input", "terminal", "--backend",
         "kinematic", "--max-seconds", "3", "--out", str(out)],
        env=sapomdp_env(TERM="xterm"), stdin=slave, stdout=slave, stderr=slave,
        start_new_session=True, preexec_fn=die_with_parent,
    )  # fmt: skip
    os.close(slave)
    try:
        while proc.poll() is None:  # drain the live display
            try:
                os.read(master, 65536)
            except OSError:
                break
        assert proc.wait(timeout=120) == 0
    finally:
        kill_group(proc)
        os.close(master)
    config = json.loads((out / "config.json").read_text())
    assert config["arbitration"]["assist_from"] == "first_input"
    steps = [json.loads(line) for line in (out / "episode.jsonl").read_text().splitlines()]
    assert steps and {s["robot_action"] for s in steps} == {"stay"}
    assert {tuple(s["ee_position"]) for s in steps} == {tuple(config["scene"]["ee_start"])}
    assert all(s["belief"] == {"bowl": 0.6, "spoon": 0.2, "lemon": 0.2} for s in steps), steps[-1]
