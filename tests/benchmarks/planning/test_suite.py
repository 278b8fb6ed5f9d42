"""Benchmark suites: checked in one line, paired by seed on the same layouts, resumable after a
kill, and reported with the targets' outcomes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from sapomdp.benchmarks.planning.report import RESULTS_NAME, run_benchmark
from sapomdp.benchmarks.planning.suite import (
    CellReport,
    MatchedTarget,
    Suite,
    analyze,
    analyze_families,
    better_target,
    compare_rows,
    evaluate_targets,
    load_suite,
    matched_target,
    never_worse_target,
)
from sapomdp.errors import UserError
from sapomdp.experiments.results import Results
from sapomdp.resources import ConfigKind, available
from tests.experiments.conftest import cli_command, cli_env, comparable, read_csv, write_spec

# 2 families × 1 operator × 3 methods × 3 layouts = 18 episodes; POMCP on 20 simulations.
SUITE = """
description = "test suite"
scenario = "family-spread"
repetitions = 3
seed = 5
[set]
"planner.budget_simulations" = 20
"episode.max_steps" = 60
[grid]
scenario = ["family-spread", "family-clutter"]
"operator.kind" = ["reactive"]
[methods]
pomcp = { "planner.kind" = "pomcp" }
hindsight = { "planner.kind" = "hindsight" }
teleop = { "planner.kind" = "teleop" }
[compare]
pairs = [["pomcp", "hindsight"], ["pomcp", "teleop"]]
[targets]
never_worse = [["pomcp", "teleop"]]
better = [["pomcp", "hindsight"]]
"""
N = 18


def _row(seed: int, method: str, success: bool, inputs: int, cell: str = "f") -> dict[str, str]:
    return {
        "spec_id": "s0",
        "config_id": f"{cell}-{method}",
        "scenario": cell,
        "operator.kind": "reactive",
        "method": method,
        "seed": str(seed),
        "success": "true" if success else "false",
        "wrong_grasp": "false" if success else "true",
        "operator_inputs": str(inputs),
        "time_to_goal_s": "2.0" if success else "",
        "planning_ms_mean": "1.0",
    }


def _suite(tmp_path: Path, text: str = SUITE) -> Suite:
    return load_suite(write_spec(tmp_path, text, "suite.toml"))


def test_the_shipped_suites_load() -> None:
    names = available(ConfigKind.BENCHMARKS)
    assert {"tiny", "planning-pays"} <= set(names)
    for name in names:
        suite = load_suite(name)
        assert suite.pairs and suite.spec.repetitions >= 1


def test_the_main_suite_has_50_layouts_per_cell_and_fixed_budgets() -> None:
    from sapomdp.experiments.spec import expand

    suite = load_suite("planning-pays")
    assert suite.spec.repetitions >= 50
    assert set(suite.cell_keys) == {"scenario", "operator.kind"}
    for c in expand(suite.spec):
        assert c.config.planner.budget_seconds == 0  # simulation counts: machine-independent


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("[methods]", "[method]"), "unknown spec key 'method'"),
        (('teleop = { "planner.kind"', 'teleop = { "planner.kinds"'), "planner.kinds"),
        (('"operator.kind" = ["reactive"]', '"planner.kind" = ["pomcp"]'), "also in [grid]"),
        (('["pomcp", "teleop"]]\n[targets]', '["pomcp", "blend"]]\n[targets]'), "'blend' is not"),
        (("[compare]", "[comparison]"), "unknown spec key 'comparison'"),
        (("better = ", "best = "), "[targets]: unknown key 'best'"),
    ],
)
def test_bad_suites_are_refused_in_one_line(
    tmp_path: Path, change: tuple[str, str], message: str
) -> None:
    with pytest.raises(UserError) as info:
        _suite(tmp_path, SUITE.replace(*change))
    assert message in str(info.value) and "\n" not in str(info.value)


def test_the_cli_refuses_a_bad_suite_with_exit_2(tmp_path: Path) -> None:
    path = write_spec(tmp_path, SUITE.replace('"pomcp", "hindsight"]]', '"pomcp", "nope"]]'))
    proc = subprocess.run(
        cli_command("benchmark", str(path), "--out", str(tmp_path / "out")),
        capture_output=True,
        text=True,
        env=cli_env(),
        timeout=300,
        check=False,
    )
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "'nope' is not a method" in proc.stderr


def test_pairs_are_matched_by_seed_not_by_order() -> None:
    a = {s: _row(s, "a", True, 10 + s) for s in (3, 1, 2)}
    b = {s: _row(s, "b", s != 2, 20 + s) for s in (2, 1, 4)}  # seed 3 and 4 unpaired
    c = compare_rows("a", "b", a, b)
    assert c.success.n == 2  # seeds 1 and 2
    assert (c.success.a_only, c.success.b_only) == (1, 0)  # seed 2: a succeeded, b did not
    assert c.operator_inputs.mean_difference.estimate == pytest.approx(-10.0)
    assert c.time_to_goal_s.n == 1  # time only where both succeeded (seed 1)


def _results(rows: list[dict[str, str]]) -> Results:
    return Results(Path("r.csv"), list(rows[0]), rows, ["method"], {}, {})


def _cells(tmp_path: Path, rows: list[dict[str, str]]) -> list[CellReport]:
    suite = _suite(
        tmp_path,
        SUITE.replace('scenario = ["family-spread", "family-clutter"]', 'scenario = ["f"]'),
    )
    return analyze(_results(rows), suite)


def test_targets_see_a_significant_shortfall_and_a_significant_gain(tmp_path: Path) -> None:
    suite_text_rows = []
    for s in range(8):  # teleop succeeds on all 8, pomcp fails on 6: p = 0.031
        suite_text_rows.append(_row(s, "teleop", True, 40))
        suite_text_rows.append(_row(s, "pomcp", s >= 6, 10))
        suite_text_rows.append(_row(s, "hindsight", True, 12 + s))
    cells = _cells(tmp_path, suite_text_rows)
    worse = never_worse_target(cells, "pomcp", "teleop")
    assert not worse.met and "MISSED" in worse.detail[0] and "p = 0.0312" in worse.detail[0]
    better = better_target(cells, "pomcp", "hindsight")
    # pomcp has 2..9 fewer inputs on all 8 layouts: Wilcoxon exact p = 2/256
    assert better.met and any("inputs" in d and "p = 0.00781" in d for d in better.detail)
    assert not better_target(cells, "hindsight", "pomcp").met


def test_a_family_pools_its_cells_paired_by_cell_and_seed(tmp_path: Path) -> None:
    suite = _suite(
        tmp_path,
        SUITE.replace('scenario = ["family-spread", "family-clutter"]', 'scenario = ["f"]').replace(
            '"operator.kind" = ["reactive"]', '"operator.kind" = ["reactive", "switching"]'
        ),
    )
    rows = []
    for k, kind in enumerate(("reactive", "switching")):  # the same seeds in both cells
        for s in range(4):  # pomcp 1..8 inputs fewer than hindsight, a different number each
            for method, inputs in (("pomcp", 10), ("hindsight", 11 + s + 4 * k), ("teleop", 30)):
                rows.append({**_row(s, method, True, inputs), "operator.kind": kind})
    results = _results(rows)
    cells, families = analyze(results, suite), analyze_families(results, suite)
    assert [c.labels["operator.kind"] for c in cells] == ["reactive", "switching"]
    assert [f.labels for f in families] == [
        {"scenario": "f", "operator.kind": "pooled (reactive, switching)"}
    ]
    (family,) = families
    assert [m.episodes for m in family.methods] == [8, 8, 8]
    pooled = family.comparisons[0]
    assert (pooled.a, pooled.b, pooled.operator_inputs.n) == ("pomcp", "hindsight", 8)
    assert pooled.operator_inputs.mean_difference.estimate == pytest.approx(-4.5)
    # 4 tables per cell: exact Wilcoxon p = 2/16 each; 8 pooled: 2/256
    per_cell, per_family = (
        t for t in evaluate_targets(cells, suite, families) if "better" in t.name
    )
    assert not per_cell.met and "p = 0.125" in per_cell.detail[1]
    assert per_family.met and "some family" in per_family.name
    assert "f, pooled (reactive, switching): inputs" in per_family.detail[0]
    assert "p = 0.00781" in per_family.detail[0]
    assert (
        analyze_families(_results([r for r in rows if r["operator.kind"] == "reactive"]), suite)
        == []
    )


def test_the_matched_target_compares_inputs_teleop_and_success(tmp_path: Path) -> None:
    rows = []
    for s in range(4):
        rows += [_row(s, "pomcp", True, 11), _row(s, "hindsight", True, 10)]
        rows += [_row(s, "teleop", True, 30)]
    cells = _cells(tmp_path, rows)
    ok = matched_target(cells, MatchedTarget("pomcp", "hindsight", "teleop", {}))
    assert ok.met and "+10 %" in ok.detail[0]
    assert "paired ratio 1.100 [1.100, 1.100]" in ok.detail[0]  # 11 against 10 on every table
    rows = [r if r["method"] != "pomcp" else {**r, "operator_inputs": "12"} for r in rows]
    miss = matched_target(_cells(tmp_path, rows), MatchedTarget("pomcp", "hindsight", "teleop", {}))
    assert not miss.met and "MISSED" in miss.detail[0]


def _data_lines(path: Path) -> int:
    if not path.exists():
        return 0
    return max(0, path.read_text(encoding="utf-8").count("\n") - 1)


def test_a_killed_benchmark_resumes_to_the_uninterrupted_results_and_reports(
    tmp_path: Path,
) -> None:
    suite_file = write_spec(tmp_path, SUITE, "suite.toml")
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        cli_command("benchmark", str(suite_file), "--out", str(out), "--workers", "1", "--quiet"),
        env=cli_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 300
        while (
            _data_lines(out / RESULTS_NAME) < 3
            and proc.poll() is None
            and time.monotonic() < deadline
        ):
            time.sleep(0.05)
        assert proc.poll() is None, "the benchmark finished before it could be killed"
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
        if proc.stderr is not None:
            proc.stderr.close()
    partial = read_csv(out / RESULTS_NAME)
    assert 3 <= len(partial) < N

    outcome = run_benchmark(suite_file, out, workers=1, progress=False)
    assert outcome.sweep is not None
    assert outcome.sweep.skipped == len(partial) and outcome.sweep.ran == N - len(partial)
    final = read_csv(out / RESULTS_NAME)
    assert final[: len(partial)] == partial

    fresh = tmp_path / "fresh"
    run_benchmark(suite_file, fresh, workers=1, progress=False)
    assert comparable(final) == comparable(read_csv(fresh / RESULTS_NAME))

    report = json.loads((out / "benchmark.json").read_text())
    assert report["episodes"] == N
    assert [c["labels"]["scenario"] for c in report["cells"]] == ["family-spread", "family-clutter"]
    for cell in report["cells"]:
        assert [m["episodes"] for m in cell["methods"]] == [3, 3, 3]
        assert all(c["success"]["n"] == 3 for c in cell["comparisons"])
    text = (out / "benchmark.md").read_text()
    assert "## Targets" in text and "pomcp vs hindsight" in text
    for png in ("success.png", "inputs.png", "paired.png"):
        assert (out / png).stat().st_size > 10_000
    again = run_benchmark(suite_file, out, workers=1, progress=False, report_only=True)
    assert again.sweep is None and again.report.read_text() == text
