"""End-to-end CLI tests: in-process through ``sapomdp.cli.main`` and, for the exit-code-2 cases,
through a subprocess (one line on stderr, no traceback)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from sapomdp.cli import main
from sapomdp.solvers.alpha import read_policy

ROOT = Path(__file__).parents[2]
TIGER = ROOT / "examples" / "problems" / "tiger.pomdp"


def _json(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict[str, object]:
    assert main(argv) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    return dict(json.loads(out[0]))


@pytest.mark.parametrize("solver", ["pbvi", "hsvi"])
def test_solve_tiger_json(solver: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "tiger.policy"
    # --time only ends a hang: the solve stops at its gap (what it reports is the same on a
    # loaded machine; the budget itself: tests/solvers/test_pbvi.py, a budget of 0)
    argv = ["solve", str(TIGER), "--solver", solver, "--time", "600", "--out", str(out), "--json"]
    report = _json(capsys, argv)
    assert report["solver"] == solver
    assert abs(float(report["value"]) - 19.37) < 0.01  # type: ignore[arg-type]
    assert float(report["lower"]) <= 19.3721 <= float(report["upper"]) + 1e-3  # type: ignore[arg-type]
    assert float(report["upper"]) - float(report["lower"]) <= 1e-3  # type: ignore[arg-type]
    assert float(report["time_s"]) > 0  # type: ignore[arg-type]
    assert report["alphas"] == len(read_policy(out, n_states=2).actions)


def test_solve_qmdp_text(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["solve", str(TIGER), "--solver", "qmdp"]) == 0
    assert capsys.readouterr().out.startswith("qmdp on ")
    report = _json(capsys, ["solve", str(TIGER), "--solver", "qmdp", "--json"])
    assert report["lower"] is None and report["upper"] == pytest.approx(189.0, abs=1e-3)


def test_evaluate_written_policy_and_builtins(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    policy = tmp_path / "tiger.policy"
    assert main(["solve", str(TIGER), "--out", str(policy)]) == 0
    capsys.readouterr()
    argv = ["evaluate", str(TIGER), "--policy", str(policy), "--runs", "150", "--seed", "3"]
    report = _json(capsys, [*argv, "--max-steps", "100", "--json"])
    assert report["runs"] == 150
    lo, hi = report["interval"]  # type: ignore[misc]
    assert lo <= 19.37 <= hi
    assert float(report["ci95"]) == pytest.approx((hi - lo) / 2)  # type: ignore[arg-type]
    again = _json(capsys, [*argv, "--max-steps", "100", "--json"])
    assert again == report  # seeded
    random = _json(capsys, ["evaluate", str(TIGER), "--policy", "random", "--runs", "20", "--json"])
    assert float(random["mean"]) < 0  # type: ignore[arg-type]


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    return subprocess.run(
        [sys.executable, "-m", "sapomdp.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=120,
    )


@pytest.fixture
def bad_files(tmp_path: Path) -> tuple[Path, Path]:
    bad_model = tmp_path / "bad.pomdp"
    bad_model.write_text("discount: 0.9\nstates: 2\nactions: 1\nobservations: 1\nT: 0 : 0 : 5 1\n")
    bad_policy = tmp_path / "bad.policy"
    bad_policy.write_text("<Policy><AlphaVector")
    return bad_model, bad_policy


def test_bad_inputs_exit_2_with_one_line_in_a_subprocess(
    tmp_path: Path, bad_files: tuple[Path, Path]
) -> None:
    bad_model, bad_policy = bad_files
    cases = [
        (["solve", str(bad_model)], "bad.pomdp:5:12: state index 5 out of range"),
        (["evaluate", str(TIGER), "--policy", str(bad_policy)], "not a policy XML file"),
        (["solve", str(TIGER), "--solver", "pomcp"], "pomcp is an online planner"),
    ]
    for argv, message in cases:
        proc = _cli(*argv, cwd=tmp_path)
        assert proc.returncode == 2, (argv, proc.stderr)
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], (argv, proc.stderr)
        assert "Traceback" not in proc.stderr and proc.stdout == ""


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["solve", "{tmp}/missing.pomdp"], "cannot read"),
        (["solve", str(TIGER), "--time", "0"], "--time must be positive"),
        (
            ["evaluate", str(TIGER), "--policy", "nonexistent"],
            "not one of: qmdp, pomcp, despot, random",
        ),
        (["evaluate", str(TIGER), "--policy", "qmdp", "--runs", "0"], "at least 1"),
        (["evaluate", str(TIGER), "--policy", "pomcp", "--planning-time", "0"], "--planning-time"),
        (["evaluate", str(TIGER), "--policy", "pomcp", "--planning-time", "nan"], "(0, 3600]"),
        (["evaluate", str(TIGER), "--policy", "pomcp", "--simulations", "0"], "--simulations"),
        (["evaluate", str(TIGER), "--policy", "pomcp", "--depth", "0"], "--depth"),
        (["evaluate", str(TIGER), "--policy", "despot", "--scenarios", "0"], "--scenarios"),
        (
            ["evaluate", str(TIGER), "--policy", "despot", "--simulations", "10"],
            "--simulations is a pomcp option",
        ),
    ],
)
def test_bad_inputs_exit_2_in_process(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main([a.format(tmp=tmp_path) for a in argv]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and captured.out == ""


def test_policy_for_another_model_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    policy = tmp_path / "corridor.policy"
    corridor = ROOT / "examples" / "problems" / "corridor.pomdp"
    assert main(["solve", str(corridor), "--solver", "qmdp", "--out", str(policy)]) == 0
    assert main(["evaluate", str(TIGER), "--policy", str(policy), "--runs", "2"]) == 2
    assert "vectors have length 5, the model 2" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["--help"], ["solve", "--help"], ["evaluate", "--help"]])
def test_help_renders(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 0
    assert "usage: sapomdp" in capsys.readouterr().out


def test_evaluate_pomcp_on_tiger_earns_a_positive_return(
    capsys: pytest.CaptureFixture[str],
) -> None:
    argv = ["evaluate", str(TIGER), "--policy", "pomcp", "--runs", "12", "--max-steps", "12"]
    assert main([*argv, "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["policy"] == "pomcp" and result["runs"] == 12
    assert result["mean"] > 0  # a random policy loses about 30 per step


@pytest.mark.parametrize(
    "name",
    ["tag.pomdp", pytest.param("rocksample_7_8.pomdp", marks=pytest.mark.slow)],  # ~15 s read
)
def test_evaluate_compiled_pomcp_on_sparse_files_for_a_planning_time(
    name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = TIGER.parent / name
    argv = ["evaluate", str(path), "--policy", "pomcp", "--planning-time", "0.02", "--runs", "2"]
    result = _json(capsys, [*argv, "--max-steps", "4", "--json"])
    assert result["runs"] == 2 and result["pomcp"]["planning_time_s"] == 0.02  # type: ignore[index]
    assert result["pomcp"]["backend"] == "numba"  # type: ignore[index]


def test_evaluate_despot_on_the_sparse_tag_file(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["evaluate", str(TIGER.parent / "tag.pomdp"), "--policy", "despot", "--runs", "2"]
    argv += ["--planning-time", "0.02", "--scenarios", "50", "--max-steps", "4", "--json"]
    result = _json(capsys, argv)
    assert result["despot"] == {"planning_time_s": 0.02, "scenarios": 50, "depth": 90}


def test_evaluate_corrects_for_the_start_states_drawn(capsys: pytest.CaptureFixture[str]) -> None:
    tag = str(TIGER.parent / "tag.pomdp")
    argv = ["evaluate", tag, "--policy", "qmdp", "--runs", "30", "--max-steps", "30"]
    report = _json(capsys, [*argv, "--json"])
    adjusted = report["mdp_control_variate"]
    assert isinstance(adjusted, dict)
    lo, hi = adjusted["interval"]
    assert lo < adjusted["mean"] < hi and adjusted["ci95"] < report["ci95"]
    assert adjusted["start_value_mean"] != adjusted["start_value_expectation"]
    assert main(argv) == 0
    text = capsys.readouterr().out.splitlines()
    assert len(text) == 2 and "corrected for the start states drawn" in text[1]
    # Tiger's two start states have the same MDP value: no control, no line
    tiger = _json(capsys, ["evaluate", str(TIGER), "--policy", "qmdp", "--runs", "5", "--json"])
    assert "mdp_control_variate" not in tiger


def test_evaluate_pomcp_backends_agree_for_a_simulation_budget(
    capsys: pytest.CaptureFixture[str],
) -> None:
    argv = ["evaluate", str(TIGER), "--policy", "pomcp", "--simulations", "200", "--runs", "3"]
    argv += ["--max-steps", "6", "--json"]
    numba = _json(capsys, argv)
    python = _json(capsys, [*argv, "--pomcp-backend", "python"])
    assert numba["mean"] == python["mean"]


def test_lookahead_execution_and_sparse_models(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    policy = tmp_path / "tiger.policy"
    assert main(["solve", str(TIGER), "--time", "2", "--out", str(policy), "--json"]) == 0
    lower = json.loads(capsys.readouterr().out)["lower"]
    argv = ["evaluate", str(TIGER), "--policy", str(policy), "--runs", "300", "--json"]
    assert main([*argv, "--execution", "lookahead"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["execution"] == "lookahead"
    assert report["interval"][1] >= lower
    assert main(["evaluate", str(TIGER), "--policy", "random", "--execution", "lookahead"]) == 2
    assert "needs an alpha-vector policy" in capsys.readouterr().err
    tag = TIGER.parent / "tag.pomdp"
    assert main(["solve", str(tag), "--solver", "hsvi", "--time", "2", "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert stats["lower"] <= stats["upper"]
    assert main(["evaluate", str(tag), "--policy", "qmdp", "--runs", "3", "--max-steps", "20"]) == 0
