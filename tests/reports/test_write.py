"""The report's numbers are the results file's numbers, in report.json, report.md and plots."""

from __future__ import annotations

import json
import statistics
from pathlib import Path

import pytest

from sapomdp.cli import main
from sapomdp.experiments.results import read_results
from sapomdp.experiments.stats import Interval
from sapomdp.experiments.sweep import run_sweep
from sapomdp.reports.markdown import fmt
from sapomdp.reports.write import write_report
from tests.experiments.conftest import read_csv, write_spec

T_975_DF3 = 3.182446305  #: t_{0.975, 3} from standard tables

SPEC = """
description = "report test"
scenario = "paper"
repetitions = 4
[grid]
"planner.kind" = ["teleop", "hindsight"]
"belief.temperature" = [0.005, 0.02]
"""


def test_report_numbers_match_the_results_file(tmp_path: Path) -> None:
    spec = write_spec(tmp_path, SPEC)
    out = tmp_path / "results.csv"
    run_sweep(spec, out, workers=1, progress=False)
    assert main(["report", str(out), "--out", str(tmp_path / "rep")]) == 0
    report = json.loads((tmp_path / "rep" / "report.json").read_text())
    md = (tmp_path / "rep" / "report.md").read_text()
    rows = read_csv(out)
    assert len(report["configurations"]) == 4
    for summary in report["configurations"]:
        mine = [r for r in rows if r["config_id"] == summary["config_id"]]
        assert len(mine) == summary["episodes"] == 4
        inputs = [float(r["operator_inputs"]) for r in mine]
        half = T_975_DF3 * statistics.stdev(inputs) / 2.0 if len(set(inputs)) > 1 else 0.0
        oi = summary["operator_inputs"]
        assert oi["estimate"] == pytest.approx(statistics.mean(inputs))
        assert oi["low"] == pytest.approx(statistics.mean(inputs) - half)
        wins = sum(r["success"] == "true" for r in mine)
        assert summary["success"]["estimate"] == wins / 4
        ok = [float(r["time_to_goal_s"]) for r in mine if r["success"] == "true"]
        ttg = summary["time_to_goal_s"]
        assert ttg["n"] == len(ok)
        if ok:
            assert ttg["estimate"] == pytest.approx(statistics.mean(ok))
        ce = statistics.mean(float(r["mean_cross_entropy_bits"]) for r in mine)
        assert summary["mean_cross_entropy_bits"]["estimate"] == pytest.approx(ce)
        # The same numbers, formatted, are in the Markdown row of this configuration.
        labels = summary["labels"]
        line = next(
            x
            for x in md.splitlines()
            if x.startswith(f"| {labels['planner.kind']} | {labels['belief.temperature']} |")
        )
        iv = Interval(oi["estimate"], oi["low"], oi["high"], oi["n"])
        assert fmt(iv, 1) in line
        assert f"| {summary['episodes']} |" in line
    # Paired against teleop: hindsight at each β.
    pairs = report["paired_vs_teleop"]
    assert {(p["planner"], p["group"]["belief.temperature"]) for p in pairs} == {
        ("hindsight", "0.005"),
        ("hindsight", "0.02"),
    }
    assert "## Against direct teleoperation" in md
    for name in ("curves.png", "beta.png", "planners.png"):
        data = (tmp_path / "rep" / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", name
        assert f"({name})" in md


def test_report_on_a_partial_file_uses_what_is_there(tmp_path: Path) -> None:
    spec = write_spec(
        tmp_path, 'scenario = "paper"\nrepetitions = 3\n[grid]\n"planner.kind" = ["blend"]\n'
    )
    out = tmp_path / "results.csv"
    run_sweep(spec, out, workers=1, progress=False)
    lines = out.read_text().splitlines(keepends=True)
    out.write_text("".join(lines[:3]))  # header + 2 episodes
    report = write_report(out)
    assert report == tmp_path / "report.md"
    summary = json.loads((tmp_path / "report.json").read_text())["configurations"][0]
    assert summary["episodes"] == 2
    assert "planners.png" not in report.read_text()  # one planner: nothing to compare
    assert read_results(out).label_keys == ["planner.kind"]
