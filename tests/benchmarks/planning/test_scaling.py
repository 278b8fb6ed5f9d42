"""The scaling study runs, resumes and reports (timings are measured, never asserted)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sapomdp.benchmarks.planning.scaling import (
    ROWS_NAME,
    ScalingSettings,
    read_rows,
    run_scaling,
    write_scaling_report,
)
from sapomdp.benchmarks.speed.belief_update import belief_update_ms
from sapomdp.cli import main
from sapomdp.config import Space
from sapomdp.errors import UserError


def test_a_small_study_runs_resumes_and_reports(tmp_path: Path) -> None:
    settings = ScalingSettings(sizes=(3, 12), layouts=1, decision_s=0.005, update_repeats=5)
    rows = run_scaling(settings, tmp_path)
    assert len(rows) == 2 * 2 * 2  # sizes × spaces × planners
    assert {(r["space"], r["n_objects"], r["planner"]) for r in rows} == {
        (s, n, p) for s in ("2d", "3d") for n in (3, 12) for p in ("pomcp", "hindsight")
    }
    for r in rows:
        assert r["decision_ms_mean"] > 0
        assert (r["simulations_mean"] is None) == (r["planner"] == "hindsight")
    # a line cut off mid-write is dropped, and only that episode runs again
    path = tmp_path / ROWS_NAME
    text = path.read_text()
    path.write_text(text[: text.rindex("\n", 0, len(text) - 1) + 1] + '{"space": "3d", "n_')
    again = run_scaling(settings, tmp_path)
    assert len(again) == 8 and len(read_rows(tmp_path)) == 8
    report = write_scaling_report(settings, tmp_path)
    text = report.read_text()
    assert "| 3d | 12 | pomcp | 1 |" in text and "load average" in text
    assert (tmp_path / "scaling.png").stat().st_size > 10_000
    payload = json.loads((tmp_path / "scaling.json").read_text())
    assert len(payload["lines"]) == 8


def test_the_belief_update_timer_runs_in_both_spaces() -> None:
    for space in Space:
        assert belief_update_ms(50, 3, space) > 0


def test_bad_settings_are_refused_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(UserError, match="must be > 0 s"):
        ScalingSettings(decision_s=0)
    assert main(["scaling", "--out", str(tmp_path), "--layouts", "0"]) == 2
    with pytest.raises(SystemExit) as info:
        main(["scaling", "--out", str(tmp_path), "--sizes", "3,x"])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].endswith(
        "'3,x' is not a comma-separated list of numbers of objects, e.g. 3,10,30"
    )
    assert "--layouts 0 must be >= 1" in err[0]
