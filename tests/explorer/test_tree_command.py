"""``sapomdp tree``: the replayed decision's tree equals what the run recorded of it."""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sapomdp.assembly import run_config
from sapomdp.autonomy.model import SharedAutonomyPOMDP
from sapomdp.cli import main
from sapomdp.config import load


def _lines(run_dir: Path, name: str) -> dict[int, dict[str, Any]]:
    rows = map(json.loads, (run_dir / name).read_text().splitlines())
    return {row["t"]: row for row in rows}


def _belief_nodes(node: dict[str, Any]) -> Iterator[dict[str, Any]]:
    yield node
    for action in node.get("children", []):
        for child in action["children"]:
            yield from _belief_nodes(child)


def _tree(run_dir: Path, step: int, capsys: pytest.CaptureFixture[str], *extra: str) -> Any:
    assert main(["tree", str(run_dir), "--step", str(step), *extra]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("step", [1, 7])
def test_the_replayed_tree_is_the_recorded_decision(
    demo_run: Path, step: int, capsys: pytest.CaptureFixture[str]
) -> None:
    steps, timings = _lines(demo_run, "episode.jsonl"), _lines(demo_run, "timings.jsonl")
    tree = _tree(demo_run, step, capsys, "--depth", "2")
    root = tree["root"]
    assert root["visits"] == tree["simulations"] == timings[step]["simulations"] == 1000
    actions = SharedAutonomyPOMDP.from_config(load()).action_names()
    rows = zip(actions, timings[step]["visits"], timings[step]["q_values"], strict=True)
    recorded = {a: (n, pytest.approx(q)) for a, n, q in rows if n}
    assert {a["action"]: (a["visits"], a["q"]) for a in root["children"]} == recorded
    assert sum(a["visits"] for a in root["children"]) == root["visits"]
    assert tree["chosen"] == steps[step]["next_action"]
    assert root["belief"] == pytest.approx(steps[step]["belief"], abs=1e-12)
    for node in _belief_nodes(root):
        assert sum(node["belief"].values()) == pytest.approx(1.0)
        if node["children"]:
            assert sum(a["visits"] for a in node["children"]) == node["visits"]


def test_the_first_decision_and_dot_output(
    demo_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    tree = _tree(demo_run, 0, capsys, "--depth", "0")
    assert tree["chosen"] == _lines(demo_run, "episode.jsonl")[1]["robot_action"]
    assert all(a["children"] == [] for a in tree["root"]["children"])
    out = tmp_path / "tree.dot"
    args = ["--format", "dot", "--depth", "1", "--min-visits", "50", "--out", str(out)]
    assert main(["tree", str(demo_run), "--step", "3", *args]) == 0
    dot = out.read_text()
    assert dot.startswith("digraph pomcp_tree {")
    assert "visits 1000" in dot  # the root


def test_a_run_that_does_not_replay_is_named(
    demo_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    changed = tmp_path / "changed"
    shutil.copytree(demo_run, changed)
    config = json.loads((changed / "config.json").read_text())
    config["episode"]["seed"] = 1  # not the seed the steps were recorded with
    (changed / "config.json").write_text(json.dumps(config))
    assert main(["tree", str(changed), "--step", "20"]) == 2
    err = capsys.readouterr().err.strip()
    assert "replay differs" in err and "step" in err and len(err.splitlines()) == 1


def test_a_run_recorded_before_steps_carried_the_operator_model_still_replays(
    demo_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    older = tmp_path / "older"
    shutil.copytree(demo_run, older)
    lines = [json.loads(x) for x in (older / "episode.jsonl").read_text().splitlines()]
    assert all("operator_model" in line for line in lines)
    for line in lines:
        del line["operator_model"]
    (older / "episode.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    assert _tree(older, 7, capsys)["chosen"] == {x["t"]: x for x in lines}[7]["next_action"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--step", "100000"], "is not a decision of this run"),
        (["--step", "-1"], "is not a decision of this run"),
        (["--step", "2", "--depth", "-1"], "--depth -1 must be >= 0"),
        (["--step", "2", "--min-visits", "-3"], "--min-visits -3 must be >= 0"),
        (["--step", "2", "--out", "/proc/x/t.json"], "no entries can be created there"),
        (["--step", "2", "--format", "svg"], "invalid choice"),
    ],
)
def test_bad_input_is_one_line_and_status_2(
    demo_run: Path, args: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert status_of(["tree", str(demo_run), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def status_of(argv: list[str]) -> int:
    """The exit status of ``sapomdp ARGV`` (argparse's errors exit)."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


def test_planners_without_a_tree_and_missing_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    hindsight = tmp_path / "hindsight"
    run_config(
        load(None, ['episode.backend="kinematic"', 'planner.kind="hindsight"',
                           "episode.max_steps=5"]), hindsight,
    )  # fmt: skip
    assert main(["tree", str(hindsight), "--step", "1"]) == 2
    assert "builds no search tree" in capsys.readouterr().err
    assert main(["tree", str(tmp_path / "nowhere"), "--step", "1"]) == 2
    assert "not a run directory" in capsys.readouterr().err


def test_a_teleop_session_replays_from_its_inputs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Decision 2 of the second episode (after a reset) of a POMCP teleop session."""
    from sapomdp.assembly import make_arm
    from sapomdp.teleop.devices import InputFrame
    from sapomdp.teleop.keymap import Action
    from sapomdp.teleop.session import TeleopSession

    config = load(None, ['episode.backend="kinematic"'])
    session_dir = tmp_path / "session"
    session = TeleopSession(config, make_arm(config), session_dir)
    frames = [InputFrame((Action.MOVE_POS_Y,))] + [InputFrame()] * 3
    frames += [InputFrame(velocity_mps=(0.08, 0.06, -0.05))] * 3
    frames += [InputFrame((Action.RESET,), (0.0, 0.0, 0.0))]
    frames += [InputFrame((Action.MOVE_NEG_X,))] * 4
    for frame in frames:
        session.apply(frame)
        session.step()
    session.close()
    steps = [json.loads(x) for x in (session_dir / "episode.jsonl").read_text().splitlines()]
    timings = [json.loads(x) for x in (session_dir / "timings.jsonl").read_text().splitlines()]
    at = next(i for i, s in enumerate(steps) if s["episode"] == 2 and s["t"] == 2)
    tree = _tree(session_dir, 2, capsys, "--episode", "2", "--depth", "1")
    assert tree["episode"] == 2 and tree["root"]["visits"] == timings[at]["simulations"]
    assert [a["visits"] for a in tree["root"]["children"]] == [
        v for v in timings[at]["visits"] if v
    ]
    assert tree["chosen"] == steps[at]["next_action"]
    assert status_of(["tree", str(session_dir), "--step", "2", "--episode", "5"]) == 2
    assert "--episode 5 is not one of [1, 2]" in capsys.readouterr().err


TIGER = Path(__file__).resolve().parents[2] / "examples" / "problems" / "tiger.pomdp"
DESPOT = ["--planner", "despot", "--scenarios", "64", "--trials", "40", "--seed", "3"]


def test_despot_tree_is_the_decision_the_episode_made(capsys: pytest.CaptureFixture[str]) -> None:
    """The exported root holds the decision's K scenarios, its trials and bounds; each action's
    scenarios split among its observations' children; the same seed rebuilds the same tree;
    and the chosen action is the one the same episode takes at that step."""
    from sapomdp.core.simulate import HistoryRecorder
    from sapomdp.core.tabular import DiscreteUpdater
    from sapomdp.explorer.despot_replay import read_model
    from sapomdp.solvers.despot import DESPOTSolver

    tree = _tree(TIGER, 2, capsys, *DESPOT, "--depth", "3")
    root = tree["root"]
    assert tree["kind"] == "despot" and tree["step"] == 2
    assert root["scenarios"] == tree["scenarios"] == 64
    assert 1 <= tree["trials"] <= 40
    model = read_model(TIGER)
    solver = DESPOTSolver(scenarios=64, max_time_s=None, max_trials=40, seed=3)
    history = HistoryRecorder(3).simulate(
        model, solver.solve(model), DiscreteUpdater(model), model.initial_belief(),
        np.random.default_rng([3, 0]),
    )  # fmt: skip
    decision = history.steps[2]
    assert tree["chosen"] == model.action_labels[decision.action]
    assert tree["trials"] == decision.info["trials"]
    assert tree["nodes"] == decision.info["tree_nodes"]
    for a, action in enumerate(root["children"]):
        assert action["scenarios"] == 64
        assert action["q_interval"] == pytest.approx(
            [decision.info["q_lower"][a], decision.info["q_upper"][a]]
        )
    for node in _belief_nodes(root):
        for action in node["children"]:
            if action["children"] and not action["omitted_children"]:
                assert sum(c["scenarios"] for c in action["children"]) == node["scenarios"]
    assert _tree(TIGER, 2, capsys, *DESPOT, "--depth", "3") == tree


def test_despot_tree_as_dot_and_its_bad_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "despot.dot"
    assert main(["tree", str(TIGER), "--step", "0", *DESPOT, "--format", "dot",
                 "--out", str(out)]) == 0  # fmt: skip
    assert "64 scenarios" in capsys.readouterr().out
    dot = out.read_text()
    assert dot.startswith("digraph despot_tree {") and "scenarios 64" in dot
    cases = [
        (["--step", "500"], "the episode (seed 3) ended after"),
        (["--step", "-2"], "--step -2 must be >= 0"),
        (["--step", "0", "--trials", "0"], "--trials must be in 1..10000000, got 0"),
        (["--step", "0", "--default-policy", "greedy"], "invalid choice"),
        (["--step", "0", "--episode", "2"], "--episode goes with --planner pomcp"),
    ]
    for args, message in cases:
        assert status_of(["tree", str(TIGER), *DESPOT, *args]) == 2
        err = capsys.readouterr().err.strip()
        assert message in err and len(err.splitlines()) == 1, err


def test_planner_and_source_must_match(
    demo_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cases = [
        (["tree", str(demo_run), "--step", "1", "--planner", "despot"], "needs a .pomdp model"),
        (["tree", str(TIGER), "--step", "1"], "needs --planner despot"),
        (["tree", str(demo_run), "--step", "1", "--trials", "5"], "--trials goes with --planner"),
        (["tree", str(tmp_path / "no.pomdp"), "--step", "0", "--planner", "despot"],
         "cannot read"),
    ]  # fmt: skip
    for argv, message in cases:
        assert status_of(argv) == 2
        err = capsys.readouterr().err.strip()
        assert message in err and len(err.splitlines()) == 1, err
