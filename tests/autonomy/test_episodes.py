"""Each simulated operator's expected outcome, on the kinematic arm."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from tests.processes import HANG_CEILING_S, die_with_parent

from sapomdp.assembly import run_config
from sapomdp.cli import main
from sapomdp.config import load

KINEMATIC = 'episode.backend="kinematic"'


@pytest.mark.parametrize("space", ["2d", "3d"])
def test_switching_operator_bowl_to_lemon_ends_at_lemon(
    paper_config_path: Path, space: str
) -> None:
    config = load(paper_config_path, [KINEMATIC, f'scene.space="{space}"'])
    result = run_config(config)
    s = result.summary
    assert s.success and s.grasped == "lemon" and s.reached == "lemon"
    assert result.records[-1].operator_input == "grasp"  # the operator asked for it
    assert s.final_belief["lemon"] >= 0.9
    early = result.records[config.operator.switch_step - 1]
    assert max(early.belief, key=early.belief.__getitem__) == "bowl"


def test_silent_operator_is_taken_to_the_default_goal_and_a_vetoable_pomcp_grasps_it(
    paper_config_path: Path,
) -> None:
    """With ``model.robot_grasp = "vetoable"`` and a wrong grasp costing what a right one gains
    (P = R = 10) POMCP grasps on the prior (bowl 0.6): its model counts on a key pressed with a
    wrong grasp to cancel it (docs/planning-diagnosis.md). At the default P = 20 it waits."""
    vetoable = [KINEMATIC, 'operator.kind="silent"', 'model.robot_grasp="vetoable"']
    config = load(paper_config_path, [*vetoable, "model.wrong_goal_penalty=10.0"])
    result = run_config(config)
    s = result.summary
    assert s.grasped == "bowl" and s.success and s.user_inputs == 0
    assert result.records[-1].robot_action == "grasp"
    waits = run_config(load(paper_config_path, [*vetoable, "episode.max_steps=60"]))
    assert waits.summary.grasped is None
    assert all(r.robot_action != "grasp" for r in waits.records)


@pytest.mark.parametrize("planner", ["hindsight", "blend", "pomcp"])
def test_silent_operator_planners_hover_at_the_default_goal_without_committing(
    paper_config_path: Path, planner: str
) -> None:
    # With no input the belief stays at the prior (bowl 0.6): below hindsight's break-even
    # (grasp beats waiting once b·R − (1 − b)·P > γ·b·R: b > 0.87 at R = 10, P = 20), blend's
    # 0.9 and POMCP's (robot_grasp = "final": no chance key will rescue a wrong grasp).
    config = load(
        paper_config_path,
        [KINEMATIC, 'operator.kind="silent"', f'planner.kind="{planner}"', "episode.max_steps=150"],
    )
    result = run_config(config)
    s = result.summary
    assert s.reached == "bowl" and s.grasped is None and not s.success and s.steps == 150
    assert all(r.robot_action != "grasp" for r in result.records)


def test_silent_operator_with_teleop_goes_nowhere(paper_config_path: Path) -> None:
    config = load(
        paper_config_path,
        [KINEMATIC, 'operator.kind="silent"', 'planner.kind="teleop"', "episode.max_steps=30"],
    )
    s = run_config(config).summary
    assert s.reached is None and not s.success and s.steps == 30


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_inconsistent_operator_keeps_belief_broad_and_robot_uncommitted(
    paper_config_path: Path, seed: int
) -> None:
    config = load(
        paper_config_path,
        [
            KINEMATIC,
            'operator.kind="inconsistent"',
            'model.prior="uniform"',
            "episode.max_steps=150",
            f"episode.seed={seed}",
        ],
    )
    result = run_config(config)
    # Random keys make up 70 % of the command, so over 150 steps they can drift the arm onto an
    # object by chance (seed 1 does at 1000 and 5000 simulations, not at 2000 or 10 000); an
    # uncommitted robot does not get there early.
    assert result.summary.reached is None or result.summary.steps >= 100
    assert result.summary.mean_entropy_bits >= 1.3  # of log2(3) = 1.585 at most
    assert max(max(r.belief.values()) for r in result.records) < 0.8


@pytest.mark.parametrize("silence", ["ignore", "reactive"])
def test_reactive_operator_presses_less_under_pomcp_than_under_teleop(
    paper_config_path: Path, silence: str
) -> None:
    """The feedback loop: the robot doing the work means fewer presses (Javdani et al. 2015).
    The paper scenario (bowl → lemon at step 6), a few seeds, both silence models."""
    for seed in (0, 1, 2):
        common = [KINEMATIC, 'operator.kind="reactive"', f'belief.silence="{silence}"']
        common.append(f"episode.seed={seed}")
        assisted = run_config(load(paper_config_path, common)).summary
        teleop = run_config(load(paper_config_path, [*common, 'planner.kind="teleop"']))
        assert assisted.success and teleop.summary.success
        assert assisted.user_inputs < 0.6 * teleop.summary.user_inputs


def test_reactive_episodes_are_reproducible_and_the_operator_state_does_not_leak(
    paper_config_path: Path,
) -> None:
    from sapomdp.assembly import build
    from sapomdp.autonomy.episode import run_episode

    overrides = [KINEMATIC, 'operator.kind="corrective"', 'belief.silence="reactive"']
    config = load(paper_config_path, overrides)
    a, b = run_config(config).records, run_config(config).records
    assert [(r.operator_input, r.ee_position) for r in a] == [
        (r.operator_input, r.ee_position) for r in b
    ]
    # one run, two episodes (teleop: the planner keeps no random state between them); the
    # operator remembers what it saw, and starts afresh with the second episode
    teleop = load(paper_config_path, [*overrides, 'planner.kind="teleop"'])
    with build(teleop) as run:
        first = [r.operator_input for r in run_episode(run).records]
        second = [r.operator_input for r in run_episode(run).records]
    assert first == second and first.count("none") > 0


def test_same_seed_gives_identical_episode_files(tmp_path: Path) -> None:
    for name in ("a", "b"):
        assert (
            main(
                [
                    "demo",
                    "--out",
                    str(tmp_path / name),
                    "--quiet",
                    "--seed",
                    "3",
                    "--backend",
                    "kinematic",
                ]
            )
            == 0
        )
    a = (tmp_path / "a" / "episode.jsonl").read_bytes()
    assert a == (tmp_path / "b" / "episode.jsonl").read_bytes()
    assert (
        main(
            [
                "demo",
                "--out",
                str(tmp_path / "c"),
                "--quiet",
                "--seed",
                "4",
                "--backend",
                "kinematic",
            ]
        )
        == 0
    )
    assert a != (tmp_path / "c" / "episode.jsonl").read_bytes()


def test_demo_writes_the_run_directory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["demo", "--out", str(out), "--quiet", "--backend", "kinematic"]) == 0
    printed = capsys.readouterr().out
    assert "success: true" in printed and 'grasped: "lemon"' in printed
    for name in (
        "episode.jsonl",
        "summary.json",
        "belief.png",
        "entropy.png",
        "cross_entropy.png",
        "belief_over_time.png",
    ):
        assert (out / name).stat().st_size > 0, name
    summary = json.loads((out / "summary.json").read_text())
    required = {
        "success",
        "reached",
        "true_goal",
        "steps",
        "time_s",
        "user_inputs",
        "final_belief",
        "mean_entropy_bits",
        "mean_cross_entropy_bits",
        "planner",
        "seed",
        "planning_ms_mean",
        "planning_ms_max",
    }
    assert required <= summary.keys()
    lines = (out / "episode.jsonl").read_text().splitlines()
    assert len(lines) == summary["steps"]
    first = json.loads(lines[0])
    assert {
        "t",
        "ee_position",
        "operator_input",
        "robot_action",
        "belief",
        "entropy_bits",
        "cross_entropy_bits",
    } <= first.keys()
    assert set(first["belief"]) == {"bowl", "spoon", "lemon"}


def test_interrupted_run_keeps_finished_steps(tmp_path: Path) -> None:
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "run"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sapomdp.cli",
            "demo",
            "--out",
            str(out),
            "--quiet",
            "--backend",
            "kinematic",
            "--set",
            "planner.budget_simulations=3000",
            "--set",
            "episode.max_steps=1000",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
        preexec_fn=die_with_parent,
    )
    episode = out / "episode.jsonl"
    deadline = time.monotonic() + HANG_CEILING_S
    while time.monotonic() < deadline and (
        not episode.exists() or episode.read_text().count("\n") < 2
    ):
        time.sleep(0.2)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    lines = episode.read_text().splitlines()
    assert lines, "no step was on disk"
    steps = [json.loads(line)["t"] for line in lines if line.endswith("}")]
    assert steps == list(range(1, len(steps) + 1))
