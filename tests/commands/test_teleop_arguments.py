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
